domain: iru-margin.circa
controller:
  - when: {iru: off}
    do: power-iru
