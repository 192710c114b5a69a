domain: merge.circa
controller:
  - when: {alarm: T, mode: a}
    do: ack
  - when: {alarm: T, mode: b}
    do: ack
  - when: {spare: T}
    do: ack
