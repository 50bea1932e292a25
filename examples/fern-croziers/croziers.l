/* Fern croziers (thesis Fig. 7.8): young fronds uncoiling, covered in brown scales
   (large flat hairs) that grow longer and denser toward the coil and, around the stem,
   thicker on its outer side (`@Hd(…, 0, 1)`: the view file's function 1 modulates the
   density around the girth). Written for sprig's examples. */

#define N 3           /* croziers */
#define S 40          /* segments of a stem */

Lsystem: 1
derivation length: S + 2
Axiom: Scales @Hm Stem [ Crozier(0, 1.0) ] [ /(120) &(12) Crozier(1, 0.85) ]
	[ /(240) &(18) Crozier(2, 0.7) ]

/* A stem rising, then rolling into a coil: its bend grows along it, its width falls.
   Scales: length and density rise toward the coil, more on the outer side. */
Crozier(k, s) --> !(0.09 * s) @Gs Seg(k, s, 0)
Seg(k, s, i) : i < S {
		x = i / S;
		bend = x < 0.5 ? 0.6 : 2 + 76 * (x - 0.5);
	} --> @Hf(1) @Hd((300 + 2400 * x * x) / (s * s), 0, 1) @Hl((0.04 + 0.08 * x) * s, 0.015 * s)
	@Hr(0.01 * s) @Hi(55, 15) @Ht(0, 40) &(bend) !(s * (0.09 - 0.055 * x))
	f(0.05 * s) @Gc(2) Seg(k, s, i + 1)
Seg(k, s, i) : i == S --> !(0.02 * s) f(0.03 * s) @Ge(2)

homomorphism
maximum depth: 2

Stem --> @Mt("leaf_bdf", 0.16, 0.28, 0.07, specular = (0.04, 0.04, 0.04), translucency = 0.3)
Scales --> @Mt("hair", 0.35, 0.18, 0.07, specular = (0.1, 0.08, 0.06), backscatter = 0.2)
endlsystem
