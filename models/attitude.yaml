# The attitude controller: dump momentum when the wheels saturate, and
# reacquire a drifting attitude on the sun sensor.
#
# Response bounds, test time 0, each TAP once: runtimes 2 and 1 s, one turn
# 3 s: R(dump-momentum) = 5 s, R(reacquire-attitude) = 4 s. The dump may
# come too late for the 4 s drift (5 is not < 4), so the attitude may drift.
# Latency bounds: a glint may start just before the drift and blind the
# sensor up to 10 s (a reliable temporal: MAX-DELAY 10 s), the pending dump
# takes up to 5 s, so L_min(attitude-lost) = 20 - 10 - 5 = 5 s > R(reacquire) = 4 s.
domain: attitude.circa
controller:
  - when: {wheels: saturated, attitude: locked}
    do: dump-momentum
  - when: {attitude: drifting, sun-sensor: valid}
    do: reacquire-attitude
certificate: ../proofs/attitude.cert.json
