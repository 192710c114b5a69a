# The reactor's controller: relieve high pressure first, scram on a lost
# pump, then close the valve, restart the pump and withdraw the rods.
#
# Response bounds (SEMANTICS.md section 2), test time 0, each TAP once:
#   runtimes r: open 0.3, scram 0.5, close 0.3, restart 1, withdraw 1 s; one turn 3.1 s
#   R(open) = R(close) = 3.4 s, R(scram) = 3.6 s, R(restart) = R(withdraw) = 4.1 s
# The tightest deadline: the pump trips, the pressure rises after 2 s while
# the scram may still be executing (a ghost); the valve is open by
# R(open) = 3.4 s after that: L_min(vessel-rupture) = 10 - 3.4 = 6.6 s >
# R(open). Core damage: the scram rule's dwell (3.6 s), the valve rule's
# (3.4 s) and the scram rule's again, once the valve is open (3.6 s):
# L_min(core-damage) = 30 - 3.6 - 3.4 - 3.6 = 19.4 s > R(scram) = 3.6 s.
domain: reactor.circa
controller:
  - when: {pressure: high, relief-valve: closed}
    do: open-relief-valve
  - when: [{rods: withdrawn, coolant: lost, pressure: normal}, {rods: withdrawn, coolant: lost, relief-valve: open}]
    do: scram
  - when: {relief-valve: open, pressure: normal, rods: inserted}
    do: close-relief-valve
  - when: {coolant: lost, rods: inserted, relief-valve: closed, pressure: normal}
    do: restart-pump
  - when: {rods: inserted, coolant: flowing, pressure: normal, relief-valve: closed}
    do: withdraw-rods
certificate: ../proofs/reactor.cert.json
