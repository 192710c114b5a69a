# Safe under the exact semantics, rejected by the seed's latency bounds.
domain: handover-one-ack.circa
controller:
  - when: {alarm: T}
    do: ack
