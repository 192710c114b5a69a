# Insertion may begin at 9 s while the unit warms until 10 s: loss and warm-up tie at 10 s.
domain: iru-late.circa
controller:
  - when: {iru: off}
    do: power-iru
