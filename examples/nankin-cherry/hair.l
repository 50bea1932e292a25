/* The cherry's fuzz: a short hair curving a little toward its tip (thesis Fig. 7.3).
   `sprig hair-template examples/nankin-cherry/hair.l -o examples/nankin-cherry/fuzz.hair`.
   Written for sprig's examples. */

Lsystem: 1
derivation length: 1
Axiom: !(1) H
H --> F(0.4) ^(12) !(0.8) F(0.35) ^(18) !(0.5) F(0.25)
endlsystem
