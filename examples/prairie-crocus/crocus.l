/* A prairie crocus (Pulsatilla; thesis Fig. 7.11 and Fig. 1.1): a hairy stem, six
   violet tepals with parallel veins and fuzzy translucency, silky hairs on their backs,
   and finger-like leaves whose colour browns toward their tips (material modules along
   them); three template hairs, about 65 000 hairs. Written for sprig's examples. */

#define S 12          /* segments of a blade */
#define L 9           /* segments of a leaf finger */

Lsystem: 1
derivation length: S + L + 4
Axiom: StemHair @Hm StemGreen @Hf(1) @Hd(32000) @Hl(0.11, 0.03) @Hr(0.0008) @Hi(40, 25)
	@Ht(0, 180) @Hp(0.5, 0.3, 0.2) !(0.05) @Gs F(0.5) @Gc(3) F(0.4) @Gc(3) [ Leaves ]
	F(0.35) @Gc(3) !(0.03) F(0.08) @Ge(3) Flower

/* Six tepals in two whorls of three, cupped. */
Flower --> [ Tepal(0) ] [ /(120) Tepal(0) ] [ /(240) Tepal(0) ]
	[ /(60) Tepal(1) ] [ /(180) Tepal(1) ] [ /(300) Tepal(1) ] Stamens
Tepal(w) --> &(28 - 8 * w) TepalBlade(0.85 - 0.07 * w)
TepalBlade(s) --> [ @Tx(1) TepalHair @Hm Violet @Hf(0) @Hb(1) @He(1) @Hd(55000) @Hl(0.09, 0.03)
	@Hr(0.0007) @Hd(400000, 0, 0, 2) @Hl(0.07, 0.02, 0, 2) @Hi(60, 20) @Hw(30, 0, 0, 1)
	@Hp(0.6, 0.3, 0.1) /(90) @#(1) !(s * func(1, 0) / 2) @Gs Seg(s, 1) ]
Seg(s, i) : i <= S --> ^(-3) !(s * func(1, i / S) / 2) f(s / S) @Gc(2) Seg(s, i + 1)
Seg(s, i) : i > S --> @Ge(2)

Stamens --> Yellow [ !(0.07) F(0.12) ] [ &(15) !(0.02) F(0.16) ] [ /(120) &(15) !(0.02) F(0.16) ]
	[ /(240) &(15) !(0.02) F(0.16) ]

/* Leaves: a whorl of narrow fingers, green browning toward their tips. */
Leaves --> [ Finger(0) ] [ /(72) Finger(1) ] [ /(144) Finger(2) ] [ /(216) Finger(3) ]
	[ /(288) Finger(4) ]
Finger(k) --> &(55 + 6 * (k % 3)) LeafHair @Hm Tint(0) @Hf(1) @Hb(1) @Hd(36000) @Hl(0.07, 0.02)
	@Hr(0.0007) @Hi(50, 20) @Hp(0.3, 0.5, 0.2) !(0.035) @Gs Knuckle(0)
Knuckle(i) : i < L --> ^(5) Tint(i / L) f(0.07) @Gc(2) Knuckle(i + 1)
Knuckle(i) : i == L --> !(0.004) f(0.04) @Ge(2)

homomorphism
maximum depth: 2

StemGreen --> @Mt("leaf_bdf", 0.14, 0.22, 0.07, translucency = 0.4)
StemHair --> @Mt("hair", 0.85, 0.84, 0.82, backscatter = -0.4)
TepalHair --> @Mt("hair", 0.9, 0.88, 0.92, backscatter = -0.5)
LeafHair --> @Mt("hair", 0.8, 0.8, 0.76, backscatter = -0.3)
Yellow --> @Mt("leaf_bdf", 0.8, 0.6, 0.05, translucency = 0.3)
/* The tepals: violet over paler parallel veins, fuzzy translucent (§5.3.2). */
Violet --> @Mt("leaf_bdf", "%m", specular = (0.03, 0.03, 0.04), translucency = 0.9,
		transparency = 0.25, cone_angle = 12, value = 0.9)
	@Ms("blend", "%m", 0.42, 0.28, 0.62, 0.26, 0.12, 0.48)
	@Ms("parallel_veins", 14, 0.012, 1.6, 20, 0, 0.4, "tepalWidth.func")
/* Green at the base browning to the tip (thesis §7.4: altering colour parameters with
   material modules). */
Tint(t) --> @Mt("leaf_bdf", 0.12 + 0.22 * t, 0.25 - 0.1 * t, 0.06, translucency = 0.5)
endlsystem
