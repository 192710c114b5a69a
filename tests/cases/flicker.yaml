# expect: violation (zone engine: a run of 21 steps, mostly one cycle)
domain: flicker.circa
controller:
  - when: {light: T, mode: a}
    do: log
  - when: {light: T, mode: b}
    do: off
schedule:
  test-time: 1ms
