# Response bounds stated per action that the latency engine accepts (the
# deadlines are 30 s and 40 s) but no TAP loop of these runtimes delivers:
# put-part-down would have to run every 3.5 s, and a pick-up takes longer.
domain: puma-tight.circa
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
response:
  push-emergency-button: 6s
  pickup-unknown-part-from-conveyor: 7s
  pickup-known-part-from-conveyor: 7s
  put-part-down: 4s
