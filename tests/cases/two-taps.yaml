# r_a = 0.6 s, r_b = 1.1 s; loop [a, b, a]: R_a = 1.7 + 0.6 = 2.3 s < 4 s, R_b = 2.3 + 1.1 = 3.4 s < 9 s.
domain: two-taps.circa
controller:
  - when: {alarm: a}
    do: clear-a
  - when: {alarm: b}
    do: clear-b
schedule:
  test-time: 100ms
  loop: [0, 1, 0]
