# The located errors of the domain and plan loaders (INTERFACE.md sections 1 and
# 2): for each named case, the text given to the loader, the line and
# column the error must name ("at"), and fragments its message must contain.
# Read by tests/casebook.py (located_errors); the cases are run by
# tests/test_grammar.py (sections syntax and domain: a domain text, read as
# m.circa) and tests/test_plan.py (section plan: a plan over the lamp domain).

syntax:
  unexpected-character:
    text: "EVENT x\n PRECONDS: ((a %))"
    at: [2, 16]
    message:
      - "found the character '%'"
      - "a name"
  unexpected-end-of-file:
    text: "EVENT x\n PRECONDS: ((a b)"
    at: [2, 18]
    message:
      - "found the end of the file where a closing parenthesis"
  missing-transition-name:
    text: "EVENT\n  PRECONDS: ((a b))"
    at: [2, 3]
    message:
      - "found PRECONDS where a name was expected"
  garbage-at-top-level:
    text: "hello world"
    at: [1, 1]
    message:
      - "found 'hello'"
      - "a new block (DOMAIN, FEATURES"
  nul-byte-is-a-located-error:
    text: "EVENT a\u0000"
    at: [1, 8]
    message:
      - "U+0000"
  non-ascii-feature-declared-is-shown-whole:
    text: "FEATURES\n  lumi\u00e8re: T nil"
    at: [2, 3]
    message:
      - "'lumi\u00e8re' is not a name"
      - "names must be ASCII"
      - "write, e.g., lumiere"
  non-ascii-feature-in-a-literal-is-shown-whole:
    text: "EVENT on PRECONDS: ((lumi\u00e8re nil)) POSTCONDS: ((lumi\u00e8re T))"
    at: [1, 22]
    message:
      - "'lumi\u00e8re' is not a name"
      - "ASCII (letters, digits and - _"
  non-ascii-transition-name:
    text: "EVENT \u00f6n PRECONDS: ((x nil)) POSTCONDS: ((x T))"
    at: [1, 7]
    message:
      - "'\u00f6n' is not a name"
  malformed-time-text:
    text: "TEMPORAL a POSTCONDS: ((x T)) MIN-DELAY: soon"
    at: [1, 42]
    message:
      - "where a number was expected"

domain:
  unknown-feature-did-you-mean:
    text: "FEATURES\n light: T nil\nEVENT a POSTCONDS: ((lihgt T))"
    at: [3, 22]
    message:
      - "no feature lihgt (did you mean light?)"
  unknown-feature-lists-features:
    text: "FEATURES\n light: T nil\nEVENT a PRECONDS: ((zzz T)) POSTCONDS: ((light T))"
    at: [3, 21]
    message:
      - "no feature zzz"
      - "hint: the features that exist: light"
  unknown-value-did-you-mean:
    text: "FEATURES\n mode: cruise insertion\nEVENT a POSTCONDS: ((mode insertoin))"
    at: [3, 27]
    message:
      - "mode has no value insertoin (did you mean insertion?)"
  unknown-value-in-initial-and-goals-1:
    text: "FEATURES\n light: T nil\nINITIAL ((light maybe))\nEVENT a POSTCONDS: ((light T))"
    at: [3, 17]
    message:
      - "light has no value maybe"
      - "T, nil"
  unknown-value-in-initial-and-goals-2:
    text: "FEATURES\n light: T nil\nGOALS ((lite T))\nEVENT a POSTCONDS: ((light T))"
    at: [3, 9]
    message:
      - "no feature lite (did you mean light?)"
  duplicate-transition-names-case-insensitive:
    text: "EVENT light_on POSTCONDS: ((x T))\nEVENT Light-On POSTCONDS: ((x nil))"
    at: [2, 7]
    message:
      - "a second transition named light-on"
      - "the first is at line 1"
  duplicate-feature-and-value-1:
    text: "FEATURES\n a: x y\n A: z\nEVENT e POSTCONDS: ((a x))"
    at: [3, 2]
    message:
      - "feature a is declared twice"
  duplicate-feature-and-value-2:
    text: "FEATURES\n a: x y X\nEVENT e POSTCONDS: ((a x))"
    at: [2, 9]
    message:
      - "value x is listed twice for feature a"
  empty-feature-domain:
    text: "FEATURES\n light:\nEVENT a POSTCONDS: ((light T))"
    at: [2, 2]
    message:
      - "feature light has an empty domain"
  duplicate-blocks:
    text: "INITIAL ((x T))\nINITIAL ((x nil))\nEVENT a POSTCONDS: ((x T))"
    at: [2, 1]
    message:
      - "a second INITIAL block"
      - "the first is at line 1"
  no-transitions-1:
    text: ""
    at: [1, 1]
    message:
      - "the domain defines no transitions"
  no-transitions-2:
    text: ";; just a comment\nFEATURES\n x: T nil\n"
    at: [1, 1]
    message:
      - "defines no transitions"
  missing-postconds:
    text: "FEATURES x: T nil\nACTION a\n  PRECONDS: ((x T))\n  WORST-CASE-EXEC-TIME: 1"
    at: [2, 1]
    message:
      - "ACTION a has no POSTCONDS"
  duplicate-field:
    text: "EVENT a\n POSTCONDS: ((x T))\n POSTCONDS: ((x nil))"
    at: [3, 2]
    message:
      - "EVENT a has a second POSTCONDS"
  temporal-max-delay-hint-names-reliable-temporal:
    text: "TEMPORAL r POSTCONDS: ((x T)) MIN-DELAY: 1\nMAX-DELAY: 2"
    at: [2, 1]
    message:
      - "hint: a transition that surely fires by MAX-DELAY is a RELIABLE-TEMPORAL"
  min-delay-above-max-delay-1:
    text: "RELIABLE-TEMPORAL r POSTCONDS: ((x T))\n  MIN-DELAY: 61 [seconds]\n  MAX-DELAY: 1 [minutes]"
    at: [3, 17]
    message:
      - "unknown time unit [minutes]"
  min-delay-above-max-delay-2:
    text: "RELIABLE-TEMPORAL r POSTCONDS: ((x T))\n  MIN-DELAY: 61 [seconds]\n  MAX-DELAY: 60000 [ms]"
    at: [2, 14]
    message:
      - "MIN-DELAY of r is greater than its MAX-DELAY"
  max-delay-must-be-positive:
    text: "RELIABLE-TEMPORAL r POSTCONDS: ((x T))\n MIN-DELAY: 0\n MAX-DELAY: 0"
    at: [3, 13]
    message:
      - "MAX-DELAY of r must be greater than 0"
  wcet-must-be-positive:
    text: "ACTION a POSTCONDS: ((x T))\n WORST-CASE-EXEC-TIME: 0.000 [ms]"
    at: [2, 24]
    message:
      - "WORST-CASE-EXEC-TIME of a must be greater than 0"
  negative-time:
    text: "TEMPORAL t POSTCONDS: ((x T))\n MIN-DELAY: -1"
    at: [2, 13]
    message:
      - "MIN-DELAY cannot be negative: -1"
  unknown-unit-did-you-mean-1:
    text: "ACTION a POSTCONDS: ((x T)) WORST-CASE-EXEC-TIME: 5 [msec]"
    at: [1, 54]
    message:
      - "unknown time unit [msec]"
      - "did you mean"
  unknown-unit-did-you-mean-2:
    text: "ACTION a POSTCONDS: ((x T)) WORST-CASE-EXEC-TIME: 5 [fortnights]"
    at: [1, 54]
    message:
      - "unknown time unit [fortnights]"
      - "units:"
  postcondition-forms-1:
    text: "EVENT a POSTCONDS: ((x T) (x nil))"
    at: [1, 27]
    message:
      - "x is assigned twice in one outcome of a"
  postcondition-forms-2:
    text: "EVENT a POSTCONDS: ((NOT (x T)))"
    at: [1, 21]
    message:
      - "a postcondition assigns one value"
  postcondition-forms-3:
    text: "EVENT a POSTCONDS: ((x (ONE-OF T nil)))"
    at: [1, 21]
    message:
      - "a postcondition assigns one value"
  contradictions-and-empty-literals-1:
    text: "EVENT a PRECONDS: ((x T) (x nil)) POSTCONDS: ((x T))"
    at: [1, 26]
    message:
      - "(x nil) contradicts an earlier literal on x: the PRECONDS of a can never hold"
  contradictions-and-empty-literals-2:
    text: "FEATURES\n x: T nil\nINITIAL ((NOT (x (ONE-OF T nil))))\nEVENT a POSTCONDS: ((x T))"
    at: [3, 10]
    message:
      - "excludes every value of x: INITIAL can never hold"
  contradictions-and-empty-literals-3:
    text: "EVENT a PRECONDS: ((x (ONE-OF T T))) POSTCONDS: ((x T))"
    at: [1, 33]
    message:
      - "value T is listed twice"
  syntax-hints-for-common-slips-1:
    text: "EVNT a POSTCONDS: ((x T))"
    at: [1, 1]
    message:
      - "found 'EVNT' where a new block"
      - "hint: did you mean EVENT?"
  syntax-hints-for-common-slips-2:
    text: "EVENT a PRECONDITIONS: ((x T)) POSTCONDS: ((x T))"
    at: [1, 9]
    message:
      - "hint: did you mean PRECONDS?"
  syntax-hints-for-common-slips-3:
    text: "EVENT a POSTCONDS: ((x T))\nTEMPORL b POSTCONDS: ((failure T)) MIN-DELAY: 3"
    at: [2, 1]
    message:
      - "'TEMPORL' is not a keyword"
      - "hint: did you mean TEMPORAL?"
  syntax-hints-for-common-slips-4:
    text: "TEMPORAL a POSTCONDS: ((x T))\n MIN-DELAY: 30 seconds"
    at: [2, 16]
    message:
      - "hint: write the unit in brackets: 30 [seconds]"
  syntax-hints-for-common-slips-5:
    text: "EVENT a PRECONDS: (NOT (x T)) POSTCONDS: ((x T))"
    at: [1, 20]
    message:
      - "found NOT where an opening parenthesis '(' (a literal) was expected"
  syntax-hints-for-common-slips-6:
    text: "FEATURES\n emergency T nil\nEVENT a POSTCONDS: ((emergency T))"
    at: [2, 2]
    message:
      - "hint: a feature is declared as  name: value value"
  syntax-hints-for-common-slips-7:
    text: "EVENT a PRECONDS: ((x ONE-OF a b)) POSTCONDS: ((x T))"
    at: [1, 23]
    message:
      - "found ONE-OF where a name was expected"
  syntax-hints-for-common-slips-8:
    text: "EVENT flip\n  POSTCONDS: ((ONE-OF ((mode a)) ((mode b))))"
    at: [2, 16]
    message:
      - "ONE-OF of outcomes inside a list of literals"
      - "hint: several outcomes replace the whole list"
      - "POSTCONDS: (ONE-OF ((f v)) ((f w)))"
  syntax-hints-for-common-slips-9:
    text: "EVENT flip POSTCONDS: (( one_of ((m a))))"
    at: [1, 26]
    message:
      - "ONE-OF of outcomes inside a list"
  unclosed-paren-hint-skips-comments-1:
    text: "EVENT a ;; (not this one\n  PRECONDS: ((x T)\n  POSTCONDS: ((x nil))"
    at: [3, 3]
    message:
      - "found POSTCONDS where a closing parenthesis was expected"
      - "the '(' at line 2, column 13 is not closed"
  unclosed-paren-hint-skips-comments-2:
    text: "TEMPORAL a POSTCONDS: ((x T)) MIN-DELAY: 30 40"
    at: [1, 45]
    message:
      - "found the number 40 where"

plan:
  unknown-top-level-key-1:
    text: "domain: lamp.circa\ncontroler: []\n"
    at: [2, 1]
    message:
      - "unknown key 'controler' in the plan (did you mean controller?)"
  unknown-top-level-key-2:
    text: "domain: lamp.circa\nwhatever: 1\n"
    at: [2, 1]
    message:
      - "unknown key 'whatever'"
      - "hint: the keys of the plan that exist: certificate, controller, domain"
  unknown-keys-in-rule-and-schedule-1:
    text: "domain: lamp.circa\ncontroller:\n  - when: {light: T}\n    does: flip\n"
    at: [4, 5]
    message:
      - "unknown key 'does' in rule 0 (did you mean do?)"
  unknown-keys-in-rule-and-schedule-2:
    text: "domain: lamp.circa\ncontroller: []\nschedule:\n  test-tme: 1ms\n"
    at: [4, 3]
    message:
      - "unknown key 'test-tme' in schedule (did you mean test-time?)"
  unknown-value-in-when-1:
    text: "domain: lamp.circa\ncontroller:\n  - when: {switch: [on, offf]}\n    do: flip\n"
    at: [3, 25]
    message:
      - "switch has no value offf (did you mean off?)"
  unknown-value-in-when-2:
    text: "domain: lamp.circa\ncontroller:\n  - when: {light: {not: maybe}}\n    do: flip\n"
    at: [3, 25]
    message:
      - "light has no value maybe"
      - "hint: the values of light that exist: T, nil"
  unknown-feature-without-close-match:
    text: "domain: lamp.circa\ncontroller:\n  - when: {zebra: T}\n    do: flip\n"
    at: [3, 12]
    message:
      - "no feature zebra"
      - "hint: the features that exist: light, switch"
  do-must-be-an-action-1:
    text: "domain: lamp.circa\ncontroller:\n  - when: {light: T}\n    do: switch-of\n"
    at: [4, 9]
    message:
      - "no action switch-of in the domain (did you mean switch-off?)"
  do-must-be-an-action-2:
    text: "domain: lamp.circa\ncontroller:\n  - when: {light: T}\n    do: burn-out\n"
    at: [4, 9]
    message:
      - "burn-out is a TEMPORAL, not an ACTION"
  rule-needs-when-and-do-1:
    text: "domain: lamp.circa\ncontroller:\n  - do: flip\n"
    at: [3, 5]
    message:
      - "rule 0 has no 'when'"
  rule-needs-when-and-do-2:
    text: "domain: lamp.circa\ncontroller:\n  - when: {light: T}\n"
    at: [3, 5]
    message:
      - "rule 0 has no 'do'"
  response-names-an-action-1:
    text: "domain: lamp.circa\nresponse:\n  light-on: 1s\n"
    at: [3, 3]
    message:
      - "light-on is an EVENT, not an ACTION"
  response-names-an-action-2:
    text: "domain: lamp.circa\nresponse:\n  flip: 0ms\n"
    at: [3, 9]
    message:
      - "the response bound of flip must be greater than 0"
  unknown-engine-1:
    text: "domain: lamp.circa\nengine: zones\n"
    at: [2, 9]
    message:
      - "unknown engine zones (did you mean zone?)"
  unknown-engine-2:
    text: "domain: lamp.circa\nengine: smt\n"
    at: [2, 9]
    message:
      - "unknown engine smt"
      - "latency, zone, exact"
  wrong-yaml-types-1:
    text: "- domain: lamp.circa\n"
    at: [1, 1]
    message:
      - "the plan must be a mapping"
  wrong-yaml-types-2:
    text: "domain: lamp.circa\ncontroller: {when: 1}\n"
    at: [2, 13]
    message:
      - "controller must be a list"
  wrong-yaml-types-3:
    text: "domain: lamp.circa\ncontroller:\n  - flip\n"
    at: [3, 5]
    message:
      - "rule 0 must be a mapping"
  wrong-yaml-types-4:
    text: "domain: lamp.circa\ncontroller:\n  - when: light\n    do: flip\n"
    at: [3, 11]
    message:
      - "the 'when' of rule 0 must be a mapping"
  wrong-yaml-types-5:
    text: "domain: [lamp.circa]\n"
    at: [1, 9]
    message:
      - "domain must be a single value"
  wrong-yaml-types-6:
    text: "domain: lamp.circa\ncontroller:\n  - when: {light: T}\n    do: [flip]\n"
    at: [4, 9]
    message:
      - "do must be a single value"
  wrong-yaml-types-7:
    text: "domain: lamp.circa\ncontroller:\n  - when: {light: }\n    do: flip\n"
    at: [3, 18]
    message:
      - "the value of light is missing"
  not-form-and-empty-lists-1:
    text: "domain: lamp.circa\ncontroller:\n  - when: {light: {nott: T}}\n    do: flip\n"
    at: [3, 20]
    message:
      - "unknown key 'nott' in the test of light (did you mean not?)"
  not-form-and-empty-lists-2:
    text: "domain: lamp.circa\ncontroller:\n  - when: {light: []}\n    do: flip\n"
    at: [3, 19]
    message:
      - "an empty list of values for light"
  not-form-and-empty-lists-3:
    text: "domain: lamp.circa\ncontroller:\n  - when: []\n    do: flip\n"
    at: [3, 11]
    message:
      - "is an empty list: it would never hold"
  not-form-and-empty-lists-4:
    text: "domain: lamp.circa\ncontroller:\n  - when: {light: {not: [T, nil]}}\n    do: flip\n"
    at: [3, 12]
    message:
      - "excludes every value of light"
  not-form-and-empty-lists-5:
    text: "domain: lamp.circa\ncontroller:\n  - when: {light: [T, t]}\n    do: flip\n"
    at: [3, 23]
    message:
      - "value T is listed twice for light"
  duplicate-keys-1:
    text: "domain: lamp.circa\nengine: zone\nengine: latency\n"
    at: [3, 1]
    message:
      - "engine is given twice in the plan"
      - "the first is at line 2"
  duplicate-keys-2:
    text: "domain: lamp.circa\ncontroller:\n  - when: {light: T, LIGHT: nil}\n    do: flip\n"
    at: [3, 22]
    message:
      - "light is given twice"
  empty-file-and-missing-domain-1:
    text: ""
    at: [1, 1]
    message:
      - "the plan file is empty"
  empty-file-and-missing-domain-2:
    text: "# only a comment\n"
    at: [1, 1]
    message:
      - "the plan file is empty"
  empty-file-and-missing-domain-3:
    text: "engine: zone\n"
    at: [1, 1]
    message:
      - "the plan names no domain"
  empty-file-and-missing-domain-4:
    text: "domain: nowhere.circa\n"
    at: [1, 9]
    message:
      - "no such domain file: nowhere.circa"
  empty-file-and-missing-domain-5:
    text: "domain: lamb.circa\n"
    at: [1, 9]
    message:
      - "no such domain file: lamb.circa"
      - "did you mean lamp.circa?"
  empty-file-and-missing-domain-6:
    text: "domain: .\n"
    at: [1, 9]
    message:
      - "the domain . is a folder, not a domain file"
  yaml-syntax-errors-are-located-1:
    text: "domain: lamp.circa\ncontroller:\n  - when: {light: T\n    do: flip\n"
    at: [4, 7]
    message:
      - "YAML syntax"
  yaml-syntax-errors-are-located-2:
    text: "domain: lamp.circa\n\tengine: zone\n"
    at: [2, 1]
    message:
      - "YAML syntax"
  yaml-syntax-errors-are-located-3:
    text: "domain: lamp.circa\n---\ndomain: lamp.circa\n"
    at: [2, 1]
    message:
      - "YAML syntax"
  yaml-tags-are-refused:
    text: "domain: !!python/object:os.system lamp.circa\n"
    at: [1, 9]
    message:
      - "unsupported YAML tag"
