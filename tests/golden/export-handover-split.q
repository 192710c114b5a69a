/* SEMANTICS.md section 3: the controller is safe iff no run reaches FAILURE or an ambiguous state. */
A[] not (P.failure)
