# expect: violation
#
# A controller that diverts on low fuel only, and forgets that shutting an
# engine down also shortens the range. An engine fire in the climb is put out
# within R(extinguish) = 8.55 s; the aircraft then flies on one engine
# towards its planned destination, which it cannot reach: cruise takes at
# least 1800 s, so 900 s after the engine was shut down (still airborne)
# single-engine-range-exceeded fires. No rule applies there at all (unless
# the fuel also runs low), so nothing preempts it. Both engines report a violation.
domain: aircraft.circa
controller:
  - when: {threat: detected, chaff: loaded}
    do: dispense-chaff
  - when: {threat: detected, chaff: spent}
    do: evasive-turn
  - when: {engine-fire: burning, threat: {not: detected}}
    do: shut-down-engine-and-extinguish
  - when: {fuel: low, route: planned, threat: {not: detected}, engine-fire: {not: burning}, phase: {not: landed}}
    do: divert-to-alternate
schedule:
  test-time: 10ms
