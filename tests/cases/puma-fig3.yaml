# The Puma controller of the seed's Fig. 3, each TAP once in the loop; the
# TAP compiler minimizes the tests, derives Max-per values and a loop.
domain: puma-fig3.circa
controller:
  - when: {emergency: T, part-in-gripper: nil}
    do: push-emergency-button
  - when: {emergency: {not: T}, part-in-gripper: nil, part-on-conveyor: T, type-of-conveyor-part: {not: square}}
    do: pickup-unknown-part-from-conveyor
  - when: {emergency: {not: T}, part-in-gripper: nil, part-on-conveyor: T, type-of-conveyor-part: square}
    do: pickup-known-part-from-conveyor
  - when: {part-in-gripper: T}
    do: put-part-down
schedule:
  test-time: 10us
