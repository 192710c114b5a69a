# expect: violation
# expect: zone verified
#
# Where the seed's latency bounds are sound but pessimistic (like the
# conformance case handover-one-rule): the controller of puma.yaml with each
# TAP once per loop.
#   runtimes r: push 2.01, pack 1.51, table 1.01, pick-known 1.01, pick-unknown 1.01 s
#   one turn = 6.55 s; R(push) = 8.56, R(pack) = 8.06, R(table) = R(pick) = 7.56 s
# Latency bounds: the light goes on during a pick-up (ghost, dwell 7.56), the
# part is packed (8.06), a new part arrives while the button rule runs (8.56):
#   L_min(emergency-failure) = 30 - 7.56 - 8.06 - 8.56 = 5.82 s  is not >  R(push) = 8.56 s
# The exact semantics sees that the arrival does not start a new episode of
# the button rule (the same rule applies before and after it): the button is
# pushed at most 7.56 + 8.06 + 8.56 = 24.18 s after the light went on, within
# 30 s. The zone engine verifies the plan; the latency engine cannot, so the
# plan asks for the exact engine, and proofs/ holds its certificate (the
# reachable zones as an inductive invariant).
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
  test-time: 10ms
  loop: [0, 1, 2, 3, 4]
engine: zone
certificate: ../proofs/puma-once-per-loop.zone.cert.json
