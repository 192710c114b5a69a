# expect: violation
#
# Dumping momentum alone: R(dump-momentum) = 2 * 2 = 4 s is not < the 4 s
# after which saturated wheels let the attitude drift (a tie: preemption
# needs <), and nothing reacquires a drifting attitude: it is lost 20 s later.
domain: attitude.circa
controller:
  - when: {wheels: saturated, attitude: locked}
    do: dump-momentum
