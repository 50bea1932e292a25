/* A backlit poplar twig (thesis Fig. 6.13): leaves in five variants, each with its own
   size and its own open venation pattern, grown by sprig when the scene is built
   (Runions et al. 2005; the thesis prepared its five textures by hand, Appendix A).
   The pattern colours a translucent leaf BDF and, through `bumpmap`, sets the veins in
   shallow troughs; the sun shines through the leaves from behind. Written for sprig's
   examples. */

#define N 9           /* leaves */
#define S 16          /* segments of a blade */

Lsystem: 1
derivation length: S + 4
Axiom: Bark !(0.05) Twig(0)

/* The twig: internodes bending a little, leaves alternating left and right, the
   youngest at the tip smallest. */
Twig(k) : k < N --> +(4 * (1 - 2 * (k % 2))) F(0.55 - 0.02 * k) !(0.05 - 0.004 * k)
	[ +(48 * (1 - 2 * (k % 2))) Petiole(k) ] Twig(k + 1)
Twig(k) : k == N --> F(0.2)

/* Variant v = k % 5 of the five: its size and its pattern's seed. */
Petiole(k) --> !(0.015) F(0.35) -(12 * (1 - 2 * (k % 2))) Blade(k % 5, 1.25 - 0.06 * k)

/* The blade: width function times its size along the turtle's path, texture space
   fitted once (v from base to tip), its material from its variant. */
Blade(v, s) --> [ @Tx(1) Material(v, s) @#(1) /(90) &(10) !(s * func(1, 0) / 2) @Gs Seg(s, 1) ]
Seg(s, i) : i <= S --> ^(1.5) /(1) !(s * func(1, i / S) / 2) f(s / S) @Gc(2) Seg(s, i + 1)
Seg(s, i) : i > S --> @Ge(2)

homomorphism
maximum depth: 2

Bark --> @Mt("leaf_bdf", 0.16, 0.13, 0.07, specular = (0.02, 0.02, 0.02), translucency = 0)

/* Venation of variant v on a blade of size s: the same node gives the leaf its colour
   (where a colour is asked) and its bumps (under `bumpmap`), one pattern for both. */
Material(v, s) --> @Mt("bumpmap", "%m", "%m")
		Veins(v, s)
		@Ms("leaf_bdf", "%m", specular = (0.03, 0.03, 0.03), specular_power = 12,
			translucency = 0.85, value = 0.7, saturation = 0.9)
			Veins(v, s)
Veins(v, s) --> @Ms("venation", width_function = "poplarWidth.func", length = s,
	width_scale = s, seed = v + 1, kill_distance = 0.004, bump_scale = 0.3,
	vein_color = (0.5, 0.55, 0.12))
endlsystem
