# Safe under the exact semantics, rejected by the seed's latency bounds.
domain: handover.circa
controller:
  - when: {alarm: T}
    do: ack
