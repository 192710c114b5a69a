# What every engine must say about the plans of tests/cases/ ("cases") and of
# the shipped models/ ("models"): the one table the latency, zone and
# simulator tests read (tests/casebook.py loads it).
#
# latency    the latency engine's verdict (SEMANTICS.md section 4): verified
#            or violation
# zone       the zone engine's verdict, the exact semantics (section 3)
# simulator  what random runs of the TAP loop (section 2) show: "safe" (no
#            failure, ever), the reason kind of the failures they find
#            (deadline, inappropriate-action, ambiguous), or "tie" (the plan
#            fails only at an exact tie, which random timings need not hit:
#            the runs must then agree with the engines, nothing more)
# error      for a bad input, the file:line its error must name
# why        the verdict by hand
#
# The latency, zone and error columns of the conformance cases are those of
# ../shared/spec/conformance/expected.json (test_casebook.py compares them
# where that folder is present). A plan without a column makes no claim for
# that engine.


cases:
  fig2.yaml:
    latency: violation
    zone: violation
    simulator: deadline
    why: "initial state emergency=T, part-in-gripper=T: no rule applies, emergency-failure fires at 30 s"
  emergency.yaml:
    latency: verified
    zone: verified
    simulator: safe
    why: "R = 4 s < 30 s"
  emergency-tie.yaml:
    latency: violation
    zone: violation
    simulator: tie
    why: "R = 30 s is not < 30 s"
  emergency-tight.yaml:
    latency: verified
    zone: verified
    simulator: safe
    why: "R = 29.999 s < 30 s"
  ghost.yaml:
    latency: violation
    zone: violation
    simulator: inappropriate-action
    why: "switch-off lands after light-flickers-off: inappropriate action"
  ghost-benign.yaml:
    latency: verified
    zone: verified
    simulator: safe
    why: "the late switch-off is harmless"
  selfloop.yaml:
    latency: violation
    zone: violation
    simulator: deadline
    why: "an action that changes nothing is an arc back to its own node: the deadline clock keeps running"
  handover-split.yaml:
    latency: violation
    zone: violation
    simulator: inappropriate-action
    why: "a new episode after switch-mode may end at 17.9 s > 10 s"
  handover-one-rule.yaml:
    latency: violation
    zone: verified
    simulator: safe
    why: "latency bounds charge the full dwell; the episode clock keeps running"
  iru.yaml:
    latency: verified
    zone: verified
    simulator: safe
    why: "warm by 10 s, insertion no sooner than 20 s"
  iru-late.yaml:
    latency: violation
    zone: violation
    simulator: tie
    why: "loss and warm-up tie at 10 s"
  iru-margin.yaml:
    latency: violation
    zone: verified
    simulator: safe
    why: "loss no sooner than 10.5 s; only clocks see it"
  bad-temporal.circa:
    error: "bad-temporal.circa:6"
    why: "TEMPORAL burn-out has no MIN-DELAY"
  bad-syntax.circa:
    error: "bad-syntax.circa:3"
    why: "POSTCONDS where a closing parenthesis was expected"
  bad-name.yaml:
    error: "bad-name.yaml:3"
    why: "no feature emergncy (did you mean emergency?)"

  # -- beyond the conformance cases ----------------------------------------------
  handover-ambiguous.yaml:
    simulator: ambiguous
    why: "rules 0 (ack) and 1 (ack-a) both hold in alarm=T, mode=a"
  iru-loose.yaml:
    simulator: deadline
    why: "insertion may begin at 6 s while the unit warms until 10 s: loss from 6.5 s"
  two-taps.yaml:
    simulator: safe
    why: "loop [a, b, a]: R_a = 2.3 s < 4 s, R_b = 3.4 s < 9 s"
  two-taps-stated.yaml:
    simulator: safe
    why: "the plan claims R = 0.7 s for clear-a, less than the loop delivers (2.3 s), but the loop is fast enough"

# The shipped plans of models/: each file also promises its verdict in its
# own comments ("# expect: violation", "# expect: zone verified"; the
# convention of .ci/models.py), and test_models.py checks the two agree.
models:
  puma.yaml:
    latency: verified
    zone: verified
    why: "the Puma arm's controller: every R below its deadline"
  puma-slow.yaml:
    latency: violation
    zone: violation
    why: "the test time of the seed's Fig. 3: the emergency button is pushed too late"
  puma-once-per-loop.yaml:
    latency: violation
    zone: verified
    why: "the latency bounds are sound but pessimistic here"
  puma-no-table.yaml:
    latency: violation
    zone: violation
    why: "without the table an unknown part blocks the gripper: parts fall off the conveyor"
  cassini.yaml:
    latency: verified
    zone: verified
    why: "both IRUs powered at once: the backup is warm before it is needed"
  cassini-reactive.yaml:
    latency: violation
    zone: violation
    why: "the backup is warmed only once the primary has failed"
  aircraft.yaml:
    latency: verified
    zone: verified
    why: "threat, fire, divert; no two rules overlap"
  aircraft-no-divert-on-fire.yaml:
    latency: violation
    zone: violation
    why: "an engine shut down shortens the range, and nothing diverts"
  aircraft-overlap.yaml:
    latency: violation
    zone: violation
    why: "the fire rule overlaps the threat rules: ambiguous"
  reactor.yaml:
    latency: verified
    zone: verified
    why: "the reactor: the relief valve opens before the vessel ruptures, the scram lands before core damage"
  reactor-no-relief.yaml:
    latency: violation
    zone: violation
    why: "no relief-valve rule: with the pressure high and the rods out no rule applies"
  rover.yaml:
    latency: verified
    zone: verified
    why: "the rover moves (its goal) and stops within 0.9 s of an obstacle, before the 1.5 s collision"
  rover-slow.yaml:
    latency: violation
    zone: violation
    why: "400 ms per test: R(stop) = 2.5 s, the obstacle is hit after 1.5 s"
  attitude.yaml:
    latency: verified
    zone: verified
    why: "a glint blinds the sun sensor at most 10 s (a reliable temporal): the attitude is reacquired in time"
  attitude-no-reacquire.yaml:
    latency: violation
    zone: violation
    why: "dumping momentum alone: a drifting attitude is never reacquired"
