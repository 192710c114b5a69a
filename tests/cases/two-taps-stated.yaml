# As two-taps, but the plan claims R = 0.7 s for clear-a, less than the loop delivers (2.3 s).
domain: two-taps.circa
controller:
  - when: {alarm: a}
    do: clear-a
  - when: {alarm: b}
    do: clear-b
schedule:
  test-time: 100ms
  loop: [0, 1, 0]
response:
  clear-a: 700ms
