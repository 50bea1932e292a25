/* Nankin cherry branches (Prunus tomentosa; thesis Fig. 7.7): young shoots and leaves
   covered in a velvety fuzz that backlighting turns into a halo. Surface hairs on the
   shoots (closed generalized cylinders), hairs on both sides of the leaves and along
   their edges (open ones), about a million in all; the sun is behind the branches.
   Written for sprig's examples. */

#define SHOOTS 3      /* side shoots */
#define N 7           /* leaves per shoot */
#define S 10          /* segments of a blade */

Lsystem: 1
derivation length: 2 * N + S + 4
Axiom: Fuzz @Hm Bark @Hf(1) @Hd(300000) @Hl(0.015, 0.005) @Hr(0.00015) @Ht(0, 180)
	@Hi(35, 15) !(0.045) @Gs Stem(0)

/* The main shoot: internodes, each with a leaf, and three side shoots. */
Stem(k) : k < N --> /(137.5) F(0.32) !(0.045 - 0.004 * k) @Gc(2)
	[ +(60) Leaf(0.55 + 0.05 * (k % 3)) ] Side(k) Stem(k + 1)
Stem(k) : k == N --> F(0.2) !(0.005) @Ge(2)

Side(k) : k % 2 == 1 && k < 2 * SHOOTS --> [ -(42) /(180) !(0.028) @Gs Shoot(0, k) ]
Side(k) : k % 2 == 0 || k >= 2 * SHOOTS --> *
Shoot(i, k) : i < N - 2 --> /(137.5) +(4) F(0.24) !(0.028 - 0.003 * i) @Gc(2)
	[ +(55) Leaf(0.42 + 0.04 * (i % 3)) ] Shoot(i + 1, k)
Shoot(i, k) : i == N - 2 --> F(0.12) !(0.004) @Ge(2)

/* A leaf on a short hairy petiole: a blade of S segments, its width from the width
   function, its hairs on both sides and, longer, along its edges. */
Leaf(s) --> !(0.012) F(0.06) /(90) &(20) Blade(s)
Blade(s) --> [ @Tx(1) Fuzz @Hm Green @Hf(1) @Hb(1) @He(1) @Hd(420000) @Hl(0.015, 0.005)
	@Hr(0.00015) @Hd(2000000, 0, 0, 2) @Hl(0.025, 0.008, 0, 2) @Hi(55, 20) @Ht(0, 180)
	@#(1) !(s * func(1, 0) / 2) @Gs Seg(s, 1) ]
Seg(s, i) : i <= S --> ^(2.5) !(s * func(1, i / S) / 2) f(s / S) @Gc(2) Seg(s, i + 1)
Seg(s, i) : i > S --> @Ge(2)

homomorphism
maximum depth: 2

/* The hairs' material (taken by `@Hm`), then the surface's. */
Fuzz --> @Mt("hair", 0.9, 0.88, 0.8, backscatter = -0.6)
Bark --> @Mt("leaf_bdf", 0.22, 0.12, 0.08, specular = (0.03, 0.03, 0.03), translucency = 0)
Green --> @Mt("leaf_bdf", 0.10, 0.24, 0.05, specular = (0.03, 0.03, 0.03),
	translucency = 0.7, value = 0.8)
endlsystem
