# Cassini orbit insertion: power the primary IRU, then the backup at once
# (without waiting for the primary to fail), switch navigation to the backup
# when the primary fails and the backup is warm, and light the main engine
# when insertion begins. The ignition rule leaves out the one situation in
# which the navigation switch is due, so no two rules overlap in a reachable
# state (they would only where insertion began with an IRU still off).
#
# Response bounds (SEMANTICS.md section 2), test time 10 ms, each TAP once:
#   runtimes r: power-primary 2.01, power-backup 2.01, switch 0.51, ignite 1.01 s
#   one turn = 5.54 s; R = 7.55, 7.55, 6.05, 6.55 s
#
# Latency bounds (SEMANTICS.md section 4):
#   insertion-begins (no sooner than 3600 s) must be preempted wherever the
#   backup is not warm. Along the longest chain (power primary 7.55, power
#   backup 7.55, both warming at most 900, the primary warm and the backup
#   warming at most 900) the primary fails while the backup still warms:
#     L_min = 3600 - 7.55 - 7.55 - 900 - 900 = 1784.9 s  >  900 s, the backup's
#     MAX-DELAY, which bounds the dwell there: insertion cannot begin first.
#   lost-attitude-on-primary (20 s): the primary fails during insertion while
#   the ignition rule runs; the ignition may land as a ghost (dwell 6.05):
#     L_min = 20 - 6.05 = 13.95 s  >  R(switch) = 6.05 s
#   insertion-window-missed (60 s): insertion begins, the primary fails
#   (6.55), navigation switches (6.05):
#     L_min = 60 - 6.55 - 6.05 = 47.4 s  >  R(ignite) = 6.55 s
# Reachable: 19 states, 20 plan-graph nodes.
domain: cassini.circa
controller:
  - when: {primary-iru: off}
    do: power-primary-iru
  - when: {backup-iru: off, primary-iru: {not: off}}
    do: power-backup-iru
  - when: {nav-iru: primary, primary-iru: failed, backup-iru: ready}
    do: switch-nav-to-backup
  - when:
      - {phase: insertion, main-engine: off, nav-iru: backup}
      - {phase: insertion, main-engine: off, primary-iru: {not: failed}}
    do: ignite-main-engine
schedule:
  test-time: 10ms
certificate: ../proofs/cassini.cert.json
