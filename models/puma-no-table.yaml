# expect: violation
#
# The controller before the AIS learned to use the table (seed, "CIRCA": the
# RTS keeps "stacking unfamiliar ones on a nearby table temporarily"): it can
# pick up and pack squares and rectangles only. A triangle or a hexagon on the
# belt matches no rule, nothing picks it up, and 45 s after it arrived it
# falls off the end of the belt (part-falls-off-conveyor). Both engines report
# a violation.
#   runtimes r: push 2.01, pack 1.51, pick-known 1.01 s; loop [0 1 0 2]:
#   R(push) = 3.52 + 2.01 = 5.53 s, R(pack) = 6.54 + 1.51 = 8.05 s, R(pick) = 7.55 s
domain: puma.circa
controller:
  - when: {emergency: T, part-in-gripper: nil}
    do: push-emergency-button
  - when: {part-in-gripper: known}
    do: pack-part-in-box
  - when: {emergency: nil, part-in-gripper: nil, part-on-conveyor: T, type-of-conveyor-part: [square, rectangle]}
    do: pickup-known-part-from-conveyor
schedule:
  test-time: 10ms
  loop: [0, 1, 0, 2]
