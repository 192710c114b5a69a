# The aircraft's controller: break a radar lock first (chaff while there is
# some, else an evasive turn), then fight an engine fire, then divert to the
# alternate on low fuel or on one engine. Each rule excludes the situations of
# the rules before it, so no two rules overlap.
#
# Response bounds (SEMANTICS.md section 2), test time 10 ms, each TAP once:
#   runtimes r: chaff 0.51, turn 3.01, extinguish 2.01, divert 1.01 s
#   one turn = 6.54 s; R = 7.05, 9.55, 8.55, 7.55 s
#
# Latency bounds (SEMANTICS.md section 4), the tightest chains:
#   threat-engages (60 s): threat detected with no chaff left (turn rule,
#   9.55 s per node), then an engine fire, top of descent and low fuel:
#     L_min = 60 - 9.55 - 9.55 - 9.55 = 31.35 s  >  R(turn) = 9.55 s
#   fire-spreads (90 s): fire in the climb (8.55), cruise reached (8.55),
#   a threat (9.55), descent (9.55), low fuel (9.55), the turn (8.55), touchdown:
#     L_min = 90 - 8.55 - 8.55 - 9.55 - 9.55 - 9.55 - 8.55 = 35.7 s  >  R(extinguish) = 8.55 s
#   fuel-exhausted (600 s) and single-engine-range-exceeded (900 s) keep
#   more than 540 s of margin over R(divert) = 7.55 s.
# Reachable: 138 states, 184 plan-graph nodes (with ghosts).
domain: aircraft.circa
controller:
  - when: {threat: detected, chaff: loaded}
    do: dispense-chaff
  - when: {threat: detected, chaff: spent}
    do: evasive-turn
  - when: {engine-fire: burning, threat: {not: detected}}
    do: shut-down-engine-and-extinguish
  - when:
      - {fuel: low, route: planned, threat: {not: detected}, engine-fire: {not: burning}, phase: {not: landed}}
      - {engine-fire: out, route: planned, threat: {not: detected}, phase: {not: landed}}
    do: divert-to-alternate
schedule:
  test-time: 10ms
certificate: ../proofs/aircraft.cert.json
