domain: puma-interface.circa
controller:
  - when: {emergency: T, part-in-gripper: nil}
    do: push-emergency-button
  - when: {emergency: nil, part-type: [square, triangle], robot-position: {not: over-box}, part-in-gripper: nil}
    do: grab
  - when: [{part-in-gripper: square}, {part-in-gripper: triangle, emergency: nil}]
    do: put-in-box
schedule:
  test-time: 500ms
  loop: [0, 1, 0, 2]
response:
  put-in-box: 12.5s
engine: zone
certificate: ../proofs/puma.cert.json
