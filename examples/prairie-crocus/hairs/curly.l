/* A curly crocus hair: pitching and rolling at every step. Written for sprig's examples:
   `sprig hair-template examples/prairie-crocus/hairs/curly.l -o examples/prairie-crocus/curly.hair` */
Lsystem: 1
derivation length: 8
Axiom: !(1) C(0)
C(i) : i < 8 --> F(0.12) ^(30) /(60) !(1 - 0.09 * (i + 1)) C(i + 1)
endlsystem
