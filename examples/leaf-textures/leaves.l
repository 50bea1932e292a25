/* Four leaves before a checkerboard, after the thesis's Fig. 6.6 (§6.2): (a) one
   painted texture under one material; (b) a procedural outline whose rim is a fuzzy,
   partly transparent leaf BDF, so the board shows blurred through it; (c) parallel veins
   with translucency added; (d) the veins branching twice and fading toward the tip.
   Written for sprig's examples. */

#define S 16          /* segments of a blade */
#define LEN 5         /* its length */

Lsystem: 1
derivation length: S + 2
Axiom: Board [ @M(0, 0, -4.8) Leaf(1) ] [ @M(0, 0, -1.6) Leaf(2) ]
	[ @M(0, 0, 1.6) Leaf(3) ] [ @M(0, 0, 4.8) Leaf(4) ]

Leaf(k) --> @Tx(1) Material(k) @#(1) !(0.02) @Gs Seg(1)
Seg(i) : i <= S --> !(0.02 + 1.25 * sin(180 * i / S) ^ 0.8) f(LEN / S) @Gc(2) Seg(i + 1)
Seg(i) : i > S --> @Ge(2)

/* The board behind them, 14 wide and 7 high, the checker texture fitted once. */
Board --> [ @M(2.5, -0.8, 0) @Tx(1) @Mt("lambert", "%m") @Ms("texture_rgb", "checker.png")
	@#(2) !(14) @Gs f(7) @Gc(1) @Ge(1) ]

homomorphism
maximum depth: 2

Material(k) : k == 1 --> @Mt("leaf_bdf", "%m", translucency = 0.8)
		@Ms("texture_rgb", "painted.png")
Material(k) : k == 2 --> Rimmed @Ms("leaf_bdf", 0.08, 0.26, 0.04, translucency = 0.8)
Material(k) : k == 3 --> Rimmed Veined(0)
Material(k) : k == 4 --> Rimmed Veined(2)

/* An outline choosing the rim (fuzzy: partly transparent, seen through a cone of 6
   degrees) over the blade. */
Rimmed --> @Mt("blend", "%m", "%m", "%m") @Ms("outline", 0.1)
	@Ms("leaf_bdf", 0.3, 0.42, 0.12, transparency = 0.7, cone_angle = 6, translucency = 0.9)

/* The blade: paler veins blended over its green. */
Veined(b) --> @Ms("leaf_bdf", "%m", translucency = 0.8)
	@Ms("blend", "%m", 0.3, 0.42, 0.12, 0.08, 0.26, 0.04)
	@Ms("parallel_veins", 9, 0.035, 1.6, 20, b, b / 2, jitter = 0.4, seed = 7)
endlsystem
