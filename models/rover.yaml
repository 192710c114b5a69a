# The rover's controller (what circa-verify synth writes for rover.circa):
# release the brake, start the drive, and stop when an obstacle is near.
#
# Response bounds, test time 0, each TAP once: runtimes 0.1, 0.3, 0.25 s,
# one turn 0.65 s: R(release-brake) = 0.75, R(start-drive) = 0.95,
# R(stop) = 0.9 s < the collision's 1.5 s (its clock starts when the
# obstacle is near and the rover moves, which is when the stop rule's
# episode starts too). Its goal, (motion moving), is reachable in two steps.
domain: rover.circa
controller:
  - when: {brake: set}
    do: release-brake
  - when: {motion: stopped, brake: released}
    do: start-drive
  - when: {motion: moving, obstacle: near}
    do: stop
certificate: ../proofs/rover.cert.json
