# The Puma arm's controller, in the style of the seed's Fig. 3: push the
# button when the light is on (the gripper must be empty), pack known parts,
# stack unknown ones on the table, and pick parts up only when the light is
# off. No two rules overlap.
#
# Response bounds (SEMANTICS.md section 2), test time 10 ms:
#   runtimes r: push 2.01, pack 1.51, table 1.01, pick-known 1.01, pick-unknown 1.01 s
#   loop [0 1 2 3 0 1 2 4], one turn = 2 * (2.01 + 1.51 + 1.01) + 1.01 + 1.01 = 11.08 s
#   R(push)  = (2.01 + 1.51 + 1.01 + 1.01) + 2.01 = 7.55 s
#   R(pack)  = (1.51 + 1.01 + 1.01 + 2.01) + 1.51 = 7.05 s
#   R(table) = (1.01 + 1.01 + 2.01 + 1.51) + 1.01 = 6.55 s
#   R(pick-known) = R(pick-unknown) = 11.08 + 1.01 = 12.09 s
#
# Latency bounds (SEMANTICS.md section 4), the tightest chains:
#   emergency-failure (30 s): the light goes on while a pick-up is under way,
#   so the pick-up may still land as a ghost (dwell min(7.55, 12.09) = 7.55);
#   then the part is packed (7.05); then, with the gripper empty and the
#   button rule running, a new part arrives (7.55):
#     L_min = 30 - 7.55 - 7.05 - 7.55 = 7.85 s  >  R(push) = 7.55 s   (margin 0.3 s)
#   part-falls-off-conveyor (45 s): a part arrives while a known part is in
#   the gripper (7.05), the light goes on during the pick-up rule (12.09),
#   the button is pushed (7.55):
#     L_min = 45 - 7.05 - 12.09 - 7.55 = 18.31 s  >  R(pick) = 12.09 s
# Reachable: 96 states, 108 plan-graph nodes (with ghosts) in the finest graph.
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
  loop: [0, 1, 2, 3, 0, 1, 2, 4]
certificate: ../proofs/puma.cert.json
