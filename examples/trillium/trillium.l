/* A trillium (thesis Fig. 6.14, Appendix A): three maroon petals with closed,
   high-order venation, the veins set into troughs on the front by the venation's height
   map (the thesis's bump map of negative height), above three green sepals and a whorl
   of three broad leaves with their own, open venation. sprig grows every pattern when
   the scene is built; the thesis prepared them by hand in an image editor (App. A, whose
   colours the petals use). Written for sprig's examples. */

#define S 14          /* segments of a blade */

Lsystem: 1
derivation length: S + 4
Axiom: Stem

/* The stem, the whorl of leaves, a short pedicel and the flower. */
Stem --> Stalk !(0.06) F(1.3) F(0.9) [ Whorl ] Stalk !(0.035) F(0.6) Flower

Whorl --> [ Leaf ] /(120) [ Leaf ] /(120) [ Leaf ]
Leaf --> &(78) !(0.03) F(0.12) Blade(2, 2.1, 2)

/* Sepals between the petals, spreading lower; the petals rising and curving out. */
Flower --> [ /(60) Sepal ] [ /(180) Sepal ] [ /(300) Sepal ]
	[ Petal ] [ /(120) Petal ] [ /(240) Petal ] Centre
Sepal --> &(72) Blade(3, 1.3, 3)
Petal --> &(50) Blade(1, 1.7, 1)

/* A blade of kind m (1 petal, 2 leaf, 3 sepal) and length s: its width function times s,
   its texture space fitted once along it. */
Blade(f, s, m) --> @Tx(1) Material(m, s) @#(1) /(90) !(s * func(f, 0) / 2) @Gs Seg(f, s, m, 1)
Seg(f, s, m, i) : i <= S --> ^(m == 2 ? 1 : 3.2) !(s * func(f, i / S) / 2) f(s / S) @Gc(2)
	Seg(f, s, m, i + 1)
Seg(f, s, m, i) : i > S --> @Ge(2)

/* Six stamens and the ovary. */
Centre --> [ Pistil ] [ Stamen ] /(60) [ Stamen ] /(60) [ Stamen ] /(60) [ Stamen ]
	/(60) [ Stamen ] /(60) [ Stamen ]
Stamen --> @Mt("leaf_bdf", 0.5, 0.38, 0.12, translucency = 0.3) &(24) !(0.014) F(0.32)
Pistil --> @Mt("leaf_bdf", 0.09, 0.01, 0.02, translucency = 0.2) !(0.07) F(0.16)

homomorphism
maximum depth: 2

Stalk --> @Mt("leaf_bdf", 0.08, 0.12, 0.03, translucency = 0.2)

/* Petals: Appendix A's two maroons (RGB 180 8 57 and 108 2 32) mixed by clouds, veins
   in its deep maroon (35 0 6), written here in linear RGB; the same node colours the
   petal and, under `bumpmap`, sets its veins into troughs. */
Material(m, s) : m == 1 --> @Mt("bumpmap", "%m", "%m") Maroon(s)
	@Ms("leaf_bdf", "%m", specular = (0.02, 0.015, 0.015), specular_power = 12,
		translucency = 0.45, value = 1, saturation = 1) Maroon(s)
Maroon(s) --> @Ms("venation", width_function = "petalWidth.func", length = s,
	width_scale = s, closed = 1, seed = 3, kill_distance = 0.0035, birth_distance = 0.014,
	growth_step = 0.0017, tip_width = 0.0012, bump_scale = 0.25,
	blade_color = (0.456, 0.0024, 0.041), blade_color2 = (0.150, 0.0006, 0.0144),
	vein_color = (0.0168, 0, 0.0018))

/* Leaves: open venation, paler veins. */
Material(m, s) : m == 2 --> @Mt("bumpmap", "%m", "%m") Netted(s)
	@Ms("leaf_bdf", "%m", specular = (0.04, 0.04, 0.04), specular_power = 30,
		translucency = 0.6, value = 0.8, saturation = 0.9) Netted(s)
Netted(s) --> @Ms("venation", width_function = "leafWidth.func", length = s,
	width_scale = s, seed = 11, kill_distance = 0.006, bump_scale = 0.2,
	vein_color = (0.25, 0.36, 0.08))

/* Sepals: plain green. */
Material(m, s) : m == 3 --> @Mt("leaf_bdf", 0.10, 0.22, 0.04, translucency = 0.6)
endlsystem
