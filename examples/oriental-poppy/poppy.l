/* An oriental poppy before it flowers (thesis Fig. 7.9, 7.10): a rosette of fronds,
   each a bent, hairy rachis with pairs of leaflets shrinking toward its tip, and a bud
   on a bent stalk. Hairs get shorter from the base of a frond to its tip and shorter on
   the backs of leaflets; young leaflets near the tips are densely hairy on both sides
   and older ones keep only their edge hairs (Fig. 7.9); a wrapping function leans the
   leaflets' hairs toward their edges. The bud carries straight hairs only (`@Hp(1,
   0)`), tilted almost tangent to it. About 120 000 hairs. Written for sprig's examples. */

#define F 7           /* fronds */
#define P 7           /* leaflet pairs of a frond */
#define S 8           /* segments of a leaflet */
#define B 14          /* segments of the bud */

Lsystem: 1
derivation length: P + S + B + 6
Axiom: Hairs @Hm [ Bud ] Fronds

Fronds --> [ Frond(0) ] [ /(51) Frond(1) ] [ /(103) Frond(2) ] [ /(154) Frond(3) ]
	[ /(206) Frond(4) ] [ /(257) Frond(5) ] [ /(309) Frond(6) ]

/* A frond: its rachis leans out and arches; leaflet pairs at every node. */
Frond(k) --> &(38 + 9 * (k % 3)) Green @Hf(1) @Hd(16000) @Hl(0.09, 0.03) @Hr(0.0012) @Hi(45, 20)
	@Ht(0, 180) @Hp(0.6, 0.4) !(0.035) @Gs Node(k, 0)
Node(k, i) : i < P {
		x = i / P;
	} --> &(7) @Hl(0.09 - 0.05 * x, 0.02) f(0.22) !(0.035 - 0.022 * x) @Gc(2)
	[ +(62) Leaflet(0.5 - 0.28 * x, x) ] [ -(62) Leaflet(0.5 - 0.28 * x, x) ] Node(k, i + 1)
Node(k, i) : i == P --> f(0.06) !(0.004) @Ge(2)

/* A leaflet: young ones (x near 1, at the frond's tip) hairy on both sides, older ones
   with edge hairs only; the backs' hairs shorter; wrapped toward the edges. */
Leaflet(s, x) --> [ @Tx(1) Green @Hf(x > 0.5) @Hb(x > 0.5) @He(1)
	@Hd(26000 + 76000 * x) @Hl(0.07 - 0.03 * x, 0.02) @Hl(0.04 - 0.02 * x, 0.01, 0, 1)
	@Hd(200000, 0, 0, 2) @Hl(0.05, 0.015, 0, 2) @Hr(0.0009) @Hw(50, 0, 2) @Hi(30, 20)
	/(90) &(10) @#(1) !(s * func(1, 0) / 2) @Gs Blade(s, 1) ]
Blade(s, i) : i <= S --> ^(3) !(s * func(1, i / S) / 2) f(s / S) @Gc(2) Blade(s, i + 1)
Blade(s, i) : i > S --> @Ge(2)

/* The bud, nodding at the end of its stalk, its hairs straight and almost tangent. */
Bud --> Green @Hf(1) @Hd(6000) @Hl(0.1, 0.02) @Hr(0.0016) @Hi(40, 15) @Hp(0.6, 0.4)
	!(0.04) @Gs f(0.4) @Gc(3) f(0.4) @Gc(3) f(0.35) @Gc(3) ^(25) f(0.3) @Gc(3)
	^(35) f(0.2) @Gc(3) Sepal @Hp(1, 0) @Hd(40000) @Hl(0.12, 0.03) @Hi(78, 6) Head(0)
Head(i) : i < B --> ^(4) !(func(2, (i + 1) / B)) f(0.5 / B) @Gc(2) Head(i + 1)
Head(i) : i == B --> @Ge(2)

homomorphism
maximum depth: 2

Green --> @Mt("leaf_bdf", 0.12, 0.24, 0.06, specular = (0.04, 0.04, 0.04), translucency = 0.6)
Sepal --> @Mt("leaf_bdf", 0.14, 0.22, 0.07, specular = (0.04, 0.04, 0.04), translucency = 0.4)
Hairs --> @Mt("hair", 0.9, 0.9, 0.86, backscatter = -0.3)
endlsystem
