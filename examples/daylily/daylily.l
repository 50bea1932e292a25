/* Daylily leaves (thesis Fig. 6.9-6.11): strap-shaped blades arching out of a rosette,
   each with its own outline width, vein number and vein width, set by its production as
   in Fig. 6.10: material(blend(outline, transmission, leaf_bdf(blend(parallel_veins,
   vein colour, blade colour))), shadow_scale). The rims are translucent, the veins wavy
   and parallel; the sun shines from behind. Written for sprig's examples. */

#define N 9           /* leaves */
#define S 24          /* segments of a blade */
#define LEN 7         /* a blade's length */

/* leafWidth.func gives the blade's width in object space along its length (the contour
   is 2 wide, so the line width is half of it): the outline and the veins read the same
   function, as in Fig. 6.10. */

Lsystem: 1
derivation length: S + 2
Axiom: P(0)

/* Leaf k: its turn about the rosette, lean, length and the three values of Fig. 6.10. */
P(k) : k < N --> [ /(k * 137.5) &(10 + 4 * (k % 3)) @Tx(1) Leaf(k) ] P(k + 1)

Leaf(k) --> Material(0.022 + 0.006 * (k % 3), 18 + 2 * (k % 4), 0.008 + 0.002 * (k % 2))
	@#(1) !(func(1, 0) / 2) @Gs Seg(k, 1)

Seg(k, i) : i <= S --> &(1 + 0.22 * i) !(func(1, i / S) / 2) f(LEN / S) @Gc(2) Seg(k, i + 1)
Seg(k, i) : i > S --> @Ge(2)

homomorphism
maximum depth: 2

Material(outlineWidth, veinNumber, veinWidth) -->
	@Mt("material", "%m", "%m")
		@Ms("blend", "%m", "%m", "%m")
			@Ms("outline", outlineWidth, "leafWidth.func")
			@Ms("transmission", 0.6, 0.94, 0.1, 0.5)
			@Ms("leaf_bdf", "%m", 0.04, 0.04, 0.04, 20, 0.9, 0.9, 0.7, 0.2, 10, 2)
				@Ms("blend", "%m", 0.5, 0.66, 0.22, 0.12, 0.32, 0.05)
					@Ms("parallel_veins", veinNumber, veinWidth, 1.6, 20, 0, 0, "leafWidth.func")
		@Ms("shadow_scale", 0.5, 0.5, 0.5)
endlsystem
