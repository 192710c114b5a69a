# expect: violation
#
# The fire rule tests only the fire, so it overlaps the threat rules: with a
# radar lock and an engine fire at the same time (reachable in cruise: a
# fire, then a threat a moment later) both dispense-chaff (or evasive-turn)
# and shut-down-engine-and-extinguish apply. The RTS would run whichever TAP
# it tests first: the controller is ambiguous (SEMANTICS.md section 2), a
# violation for both engines, whatever the deadlines.
domain: aircraft.circa
controller:
  - when: {threat: detected, chaff: loaded}
    do: dispense-chaff
  - when: {threat: detected, chaff: spent}
    do: evasive-turn
  - when: {engine-fire: burning}
    do: shut-down-engine-and-extinguish
  - when:
      - {fuel: low, route: planned, threat: {not: detected}, engine-fire: {not: burning}, phase: {not: landed}}
      - {engine-fire: out, route: planned, threat: {not: detected}, phase: {not: landed}}
    do: divert-to-alternate
schedule:
  test-time: 10ms
