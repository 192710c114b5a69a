# Insertion may begin at 6 s while the unit warms until 10 s: loss from 6.5 s.
domain: iru-loose.circa
controller:
  - when: {iru: off}
    do: power-iru
