/* A tuft of hairs on a short stub, for comparing hair rendering with Mitsuba 3
   (`scripts/compare-mitsuba --model examples/hair-tuft`): about 2000 hairs shaded with
   the physically based hair model of Chiang et al. 2016 (`model = 1`), which Mitsuba's
   `hair` BSDF implements too. Written for sprig's examples. */

Lsystem: 1
derivation length: 1
Axiom: Hairs @Hm Stub @Hf(1) @Hd(5000) @Hl(0.6, 0.15) @Hr(0.004) @Hi(20, 15) @Ht(0, 180)
	!(0.25) @Gs f(0.25) @Gc(4) f(0.25) @Ge(4)

homomorphism
maximum depth: 2

Stub --> @Mt("lambert", diffuse = (0.3, 0.25, 0.2))
Hairs --> @Mt("hair", 0.75, 0.6, 0.35, model = 1, roughness = 0.3)
endlsystem
