/* Placement probabilities (thesis §7.3.4, Fig. 7.6): two hairy stems with the same two
   template hairs, a straight one and a curly one (the view file's `hair:`). On the
   left `@Hp(0.85, 0.15)`: straight hairs dominate; on the right `@Hp(0.15, 0.85)`:
   curly ones. (The camera looks along +z: +x is on the left.) Written for sprig's
   examples. */

Lsystem: 1
derivation length: 1
Axiom: [ @M(0.7, 0, 0) Stem(0.85) ] [ @M(-0.7, 0, 0) Stem(0.15) ]

Stem(p) --> Pale @Hm Green @Hf(1) @Hd(700) @Hl(0.28, 0.05) @Hr(0.004) @Hi(20, 10)
	@Ht(0, 180) @Hp(p, 1 - p) !(0.3) @Gs f(1) @Gc(4) f(1) @Gc(4) f(1) @Ge(4)

homomorphism
maximum depth: 2

Green --> @Mt("leaf_bdf", 0.12, 0.22, 0.06, translucency = 0.3)
Pale --> @Mt("hair", 0.8, 0.8, 0.72)
endlsystem
