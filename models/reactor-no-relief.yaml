# expect: violation
#
# The reactor's controller without its relief-valve rule. Runtimes scram
# 0.5, close 0.3, restart 1, withdraw 1 s: one turn 2.8 s, R(scram) = 3.3 s,
# R(close) = 3.1 s, R(restart) = R(withdraw) = 3.8 s. Once the pump trips
# the pressure may rise (after 2 s) before the scram is due; with the
# pressure high, the valve closed and the rods out no rule applies, so the
# core is damaged 30 s after the trip (and the vessel would rupture 10 s
# after the pressure rose).
domain: reactor.circa
controller:
  - when: [{rods: withdrawn, coolant: lost, pressure: normal}, {rods: withdrawn, coolant: lost, relief-valve: open}]
    do: scram
  - when: {relief-valve: open, pressure: normal, rods: inserted}
    do: close-relief-valve
  - when: {coolant: lost, rods: inserted, relief-valve: closed, pressure: normal}
    do: restart-pump
  - when: {rods: inserted, coolant: flowing, pressure: normal, relief-valve: closed}
    do: withdraw-rods
