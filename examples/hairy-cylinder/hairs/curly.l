/* A curly template hair (thesis §7.2.2, Fig. 7.3): eight short steps, each pitching
   and rolling the turtle, the hair thinning toward its tip. Written for sprig's
   examples; `sprig hair-template examples/hairy-cylinder/hairs/curly.l -o curly.hair`
   writes the template the cylinder's view file names. */

Lsystem: 1
derivation length: 8
Axiom: !(1) C(0)
C(i) : i < 8 --> F(0.11) ^(32) /(55) !(1 - 0.075 * (i + 1)) C(i + 1)
endlsystem
