/* A stochastic bush. Each apex A branches in one of three ways, chosen at random
   with weights 2 : 1 : 1; internodes I double in length every step. The
   homomorphism says how apices and internodes look without touching the
   derivation. Written for sprig's examples. */

#define ANGLE 22.5
#define STEPS 6

Lsystem: 1
seed: 2024
derivation length: STEPS
Axiom: #(0.4) ;(2) A

A --> I [+(ANGLE) A] [-(ANGLE) A] I A : 2
A --> I [/(90) +(ANGLE) A] A          : 1
A --> I A                             : 1
I --> I I

homomorphism
A --> ;(3) @O(0.6)
I --> F(1)
endlsystem
