# One rule for both modes: ack within R = 6 s < 10 s (exact engine: verified).
domain: handover.circa
controller:
  - when: {alarm: T}
    do: ack
