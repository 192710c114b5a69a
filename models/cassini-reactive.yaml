# expect: violation
#
# The "reactive" controller Gat's scenario warns against: warm the backup IRU
# only once the primary has failed. If the primary fails shortly before
# insertion can begin (say at 3590 s), the backup is powered by 3597.55 s but
# needs at least 600 s to warm; insertion begins at 3600 s, and 20 s later
# guidance has lost its attitude reference (lost-attitude-on-primary). No
# rule may light the engine either while navigation waits for the backup,
# so 60 s into insertion the window is missed (insertion-window-missed).
# No response bound helps: the backup's warm-up (MIN-DELAY 600 s) is longer
# than the 20 s the insertion allows. Both engines report a violation.
domain: cassini.circa
controller:
  - when: {primary-iru: off}
    do: power-primary-iru
  - when: {backup-iru: off, primary-iru: failed}
    do: power-backup-iru
  - when: {nav-iru: primary, primary-iru: failed, backup-iru: ready}
    do: switch-nav-to-backup
  - when:
      - {phase: insertion, main-engine: off, nav-iru: backup}
      - {phase: insertion, main-engine: off, primary-iru: {not: failed}}
    do: ignite-main-engine
schedule:
  test-time: 10ms
