# expect: violation
#
# The controller of puma.yaml with the test time of the seed's Fig. 3 (its
# push_emergency_button has Runtime 2.52 s for a WCET of 2.0 s: 0.52 s of
# test) and each TAP once in the loop:
#   runtimes r: push 2.52, pack 2.02, table 1.52, pick-known 1.52, pick-unknown 1.52 s
#   one turn = 9.10 s; R(push) = 11.62, R(pack) = 11.12, R(table) = R(pick) = 10.62 s
# The light goes on just as the pick-up of a square starts. The pick-up
# still lands (a ghost) up to 10.62 s later; packing the square takes up to
# 11.12 s more, and the button rule up to 11.62 s more: the button may be
# pushed 10.62 + 11.12 + 11.62 = 33.36 s after the light, and the light
# fails at 30 s. Latency bounds: along the same path
#   L_min(emergency-failure) = 30 - 10.62 - 11.12 = 8.26 s  is not >  R(push) = 11.62 s.
# Both engines report a violation (the exact one with the run above).
domain: puma.circa
controller:
  - when: {emergency: T, part-in-gripper: nil}
    do: push-emergency-button
  - when: {part-in-gripper: known}
    do: pack-part-in-box
  - when: {part-in-gripper: unknown}
    do: put-part-on-table
  - when: {emergency: nil, part-in-gripper: nil, part-on-conveyor: T, type-of-conveyor-part: [square, rectangle]}
    do: pickup-known-part-from-conveyor
  - when: {emergency: nil, part-in-gripper: nil, part-on-conveyor: T, type-of-conveyor-part: {not: [square, rectangle]}}
    do: pickup-unknown-part-from-conveyor
schedule:
  test-time: 520ms
