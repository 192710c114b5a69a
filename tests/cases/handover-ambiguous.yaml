# Two rules with different actions hold together where the alarm is on in
# mode a: the controller is ambiguous (SEMANTICS.md section 2).
domain: handover.circa
controller:
  - when: {alarm: T}
    do: ack
  - when: {alarm: T, mode: a}
    do: ack-a
