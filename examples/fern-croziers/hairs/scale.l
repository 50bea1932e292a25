/* A fern scale (thesis Fig. 7.8): a short, broad, slightly curled hair, wide at its
   base and pointed. `sprig hair-template examples/fern-croziers/hairs/scale.l -o
   examples/fern-croziers/scale.hair`. Written for sprig's examples. */

Lsystem: 1
derivation length: 1
Axiom: !(1) S
S --> F(0.3) ^(15) !(0.7) F(0.3) ^(20) !(0.35) F(0.25) ^(25) !(0.1) F(0.15)
endlsystem
