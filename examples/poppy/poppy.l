/* A poppy-like flower for the thesis's translucency figures (Fuhrer 2005, §5.3, Fig.
   5.7): four thin, translucent red petals (Bezier patches, petal.s) in a cup around a
   seed capsule and a ring of dark stamens. The petals are `leaf_bdf` materials with high
   translucency, some transparency and a small cone angle, and a shadow shader as in the
   thesis (light passing a petal on shadow rays is scaled by its red transmittance), so
   that lit from behind the stamens' shadows show through them, and lit from the front
   the stamens are seen, fuzzily, through the front petal. Written for sprig's examples. */

#define NS 60        /* stamens */

Lsystem: 1
derivation length: 1
Axiom: Stem Flower

homomorphism
maximum depth: 64

Stem --> @Mt("lambert", diffuse = (0.16, 0.32, 0.08)) !(0.16) @Gs
	f(1.5) @Gc(3) +(4) f(1.5) @Gc(3) -(7) f(1.5) @Gc(3) +(3) f(1.0) @Ge(3)

/* The capsule, the stamens, the petals: two outer ones, then two inner ones. */
Flower --> [ @Mt("phong", diffuse = (0.32, 0.42, 0.2), specular = (0.08, 0.08, 0.08),
		coefficient = 25) f(0.3) @O(0.33) f(0.3)
		@Mt("lambert", diffuse = (0.25, 0.1, 0.3)) @O(0.14) ]
	@Mt("lambert", diffuse = (0.04, 0.03, 0.03)) Stamens(NS)
	@Mt("material", "%m", "%m")
		@Ms("leaf_bdf", diffuse = (0.6, 0.09, 0.03), specular = (0.05, 0.05, 0.05),
			specular_power = 30, value = 0.8, saturation = 0.95, translucency = 0.8,
			transparency = 0.15, cone_angle = 8, samples = 4)
		@Ms("shadow_scale", 0.45, 0.07, 0.02)
	[ &(78) ~p(2.3) ] /(180) [ &(78) ~p(2.3) ]
	/(90) f(0.05) [ &(66) ~p(1.8) ] /(180) [ &(66) ~p(1.8) ]

Stamens(n) : n > 0 --> /(137.5) [ &(30 + 12 * (n % 3)) !(0.035) @Gs f(0.15) @Gc(2)
	f(1.0 + 0.08 * (n % 4)) @Ge(2) @O(0.08) ] Stamens(n - 1)
endlsystem
