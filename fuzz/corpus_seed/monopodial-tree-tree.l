/* A monopodial tree in the manner of The Algorithmic Beauty of Plants (§2.2):
   a trunk A puts out lateral branches B that alternate sub-branches C. Each
   axis shortens by R1 and branches by R2; widths follow a pipe-like ratio.
   Written for sprig's examples. */

#define R1 0.9     /* contraction ratio of the trunk */
#define R2 0.6     /* contraction ratio of the branches */
#define A0 45      /* branching angle from the trunk */
#define A2 45      /* branching angle of lateral axes */
#define D  137.5   /* divergence angle */
#define WR 0.707   /* width decrease rate */

Lsystem: 1
derivation length: 10
Axiom: A(1,10)

A(l,w) --> !(w) F(l) [&(A0) B(l*R2, w*WR)] /(D) A(l*R1, w*WR)
B(l,w) --> !(w) F(l) [-(A2) @v C(l*R2, w*WR)] C(l*R1, w*WR)
C(l,w) --> !(w) F(l) [+(A2) @v B(l*R2, w*WR)] B(l*R1, w*WR)
endlsystem
