/* Hyacinth leaves (thesis Fig. 6.12): broad strap leaves rising from the bulb, each
   with its own pattern of parallel veins that branch twice and fade toward the tip (the
   pattern's seed is the material module's place in the string, so no two leaves share
   one). Written for sprig's examples. */

#define N 7           /* leaves */
#define S 24          /* segments of a blade */
#define LEN 6         /* a blade's length */

Lsystem: 1
derivation length: S + 2
Axiom: P(0)

P(k) : k < N --> [ /(k * 137.5) &(6 + 5 * (k % 3)) @Tx(1) Leaf(k) ] P(k + 1)

/* leafWidth.func gives the blade's width in object space (the contour is 2 wide). */
Leaf(k) --> Material(5 + (k % 3)) @#(1) !(func(1, 0) / 2) @Gs Seg(k, 1)

Seg(k, i) : i <= S --> &(0.4 + 0.12 * i) !(func(1, i / S) / 2) f(LEN / S) @Gc(2)
	Seg(k, i + 1)
Seg(k, i) : i > S --> @Ge(2)

homomorphism
maximum depth: 2

/* Veins paler than the blade, branching twice, fading toward the tip. */
Material(veins) -->
	@Mt("material", "%m", "%m")
		@Ms("blend", "%m", "%m", "%m")
			@Ms("outline", 0.015, "leafWidth.func")
			@Ms("transmission", 0.55, 0.8, 0.2, 0.5)
			@Ms("leaf_bdf", "%m", 0.05, 0.05, 0.05, 30, 0.9, 0.9, 0.7, 0, 10, 1)
				@Ms("blend", "%m", 0.62, 0.78, 0.36, 0.1, 0.32, 0.05)
					@Ms("parallel_veins", veins, 0.03, 1.6, 20, 2, 0.85, "leafWidth.func")
		@Ms("shadow_scale", 0.5, 0.5, 0.5)
endlsystem
