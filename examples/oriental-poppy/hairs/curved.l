/* A curved poppy hair: pitching to and fro. Written for sprig's examples:
   `sprig hair-template examples/oriental-poppy/hairs/curved.l -o examples/oriental-poppy/curved.hair` */
Lsystem: 1
derivation length: 6
Axiom: !(1) W(0)
W(i) : i < 6 --> F(0.16) ^(i % 2 == 0 ? 28 : -28) !(1 - 0.12 * (i + 1)) W(i + 1)
endlsystem
