/* A straight template hair, bending a little toward its thin tip (thesis Fig. 7.3).
   Written for sprig's examples; `sprig hair-template
   examples/hairy-cylinder/hairs/straight.l -o straight.hair`. */

Lsystem: 1
derivation length: 1
Axiom: !(1) S
S --> F(0.5) ^(4) !(0.8) F(0.3) ^(6) !(0.5) F(0.2)
endlsystem
