/* A straight bristle-like poppy hair. Written for sprig's examples:
   `sprig hair-template examples/oriental-poppy/hairs/straight.l -o examples/oriental-poppy/straight.hair` */
Lsystem: 1
derivation length: 1
Axiom: !(1) H
H --> F(0.4) ^(5) !(0.8) F(0.35) ^(8) !(0.5) F(0.25)
endlsystem
