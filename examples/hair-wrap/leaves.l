/* Hair wrapping (thesis §7.3.3, Fig. 7.5): two leaf blades seen end on, hairy on both
   sides. On the left no wrap: the hairs stand perpendicular to the surface. On the
   right `@Hw(60, 0, 1)` with the view file's function 1, a profile from -1 at one edge
   through 0 on the midrib to 1 at the other (positive wrap leans a hair toward the edge
   at u = 1), leans the hairs toward the edges, so that near them they wrap around to
   the other side. (The camera looks along +z: +x is on the left.) Written for sprig's
   examples. */

Lsystem: 1
derivation length: 1
Axiom: [ @M(0.55, 0, 0) Blade(0) ] [ @M(-0.55, 0, 0) Blade(60) ]

Blade(w) --> Pale @Hm Green @Hf(1) @Hb(1) @Hd(1500) @Hl(0.12, 0.02) @Hr(0.003)
	@Hw(w, 0, 1) &(90) /(90) @#(1) !(0.3) @Gs f(0.4) @Gc(4) f(0.4) @Ge(4)

homomorphism
maximum depth: 2

Green --> @Mt("leaf_bdf", 0.10, 0.26, 0.05, translucency = 0.6)
Pale --> @Mt("hair", 0.75, 0.78, 0.65)
endlsystem
