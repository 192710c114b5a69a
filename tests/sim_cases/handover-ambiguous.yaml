# Both rules hold once the alarm is on in mode a: different actions, ambiguous.
domain: handover.circa
controller:
  - when: {alarm: T}
    do: ack
  - when: {alarm: T, mode: a}
    do: ack-a
