/* Leaves whose materials change along the stem, after the lupine of the thesis (Fuhrer
   2005, §4.6, Algorithm 2, Fig. 4.6): every leaf gets its own shade tree,
   material(bumpmap(texture_bumpmap_normal, phong), shadow_scale), from its relative
   height d: lower leaves yellowish with deep bumps, upper ones deep green, smoother and
   waxier. The bump texture bumps.png and these files were made for sprig's examples. */

#define N 10          /* internodes */
#define DIV 137.5     /* divergence angle */

Lsystem: 1
derivation length: N + 1
Axiom: ;(1) !(0.6) @Gs A(1)

A(k) : k <= N --> !(0.6 * (1 - k / (N + 3))) f(1.2) @Gc(3) [ L(k) ] /(DIV) A(k + 1)
A(k) : k > N --> f(0.8) @Ge(3)

homomorphism
maximum depth: 2

/* The leaf's material (lines as Algorithm 2), then its blade as in flowering-stem. */
L(k) : 1 {
		d = (k - 1) / (N - 1);
		r = 0.55 - 0.45 * d;
		g = 0.6 - 0.15 * d;
		b = 0.12 - 0.08 * d;
		bumpiness = 2.3 - 2 * d;
		coefficient = 20 - d * 18;
		specular_scale = 0.2 + 0.8 * d;
	} --> @Mt("material", "%m", "%m")
		@Ms("bumpmap", "%m", "%m")
			@Ms("texture_bumpmap_normal", "bumps.png", 3, bumpiness, 1)
			@Ms("phong", 0, 0, 0, r, g, b, "%s", coefficient, specular_scale)
		@Ms("shadow_scale", 0.2, 0.25, 0.2)
	@#(1) @!(10) &(50) !(0.08) @Gs
	f(0.3) @Gc(2) &(6) !(0.9 * (1.6 - k / 10)) f(0.9 * (1.6 - k / 10)) @Gc(3)
	&(10) !(1.2 * (1.6 - k / 10)) f(1.0 * (1.6 - k / 10)) @Gc(3)
	&(14) !(0.9 * (1.6 - k / 10)) f(1.0 * (1.6 - k / 10)) @Gc(3)
	&(18) !(0.01) f(0.9 * (1.6 - k / 10)) @Ge(3)
endlsystem
