/* A hair bending gently over. Written for sprig's examples:
   `sprig hair-template examples/hair-tuft/hairs/bent.l -o examples/hair-tuft/bent.hair` */
Lsystem: 1
derivation length: 6
Axiom: !(1) B(0)
B(i) : i < 6 --> F(0.17) ^(9) !(1 - 0.1 * (i + 1)) B(i + 1)
endlsystem
