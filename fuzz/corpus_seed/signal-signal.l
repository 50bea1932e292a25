/* A signal S travels up a branching axis one internode a per step. The left
   context S < a sees S across the turn symbols and the side branches, which
   `ignore:` and the bracket rules skip. Written for sprig's examples. */

Lsystem: 1
derivation length: 12
ignore: +-
Axiom: S a [+a] a [-a a] a [+a] a a

S < a --> S
S --> a

homomorphism
a --> ;(1) F(1)
S --> ;(2) F(1)
endlsystem
