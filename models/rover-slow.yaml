# expect: violation
#
# The rover's controller with 400 ms per TAP test: runtimes release-brake
# 0.5, start-drive 0.7, stop 0.65 s; one turn 1.85 s, so R(stop) =
# 1.85 + 0.65 = 2.5 s, and an obstacle that appears while the rover moves
# is hit after 1.5 s, before the stop is due.
domain: rover.circa
controller:
  - when: {brake: set}
    do: release-brake
  - when: {motion: stopped, brake: released}
    do: start-drive
  - when: {motion: moving, obstacle: near}
    do: stop
schedule:
  test-time: 400ms
