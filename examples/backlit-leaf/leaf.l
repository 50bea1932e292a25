/* One leaf lit from behind (thesis Fig. 5.2c, 5.4): a blade swept from an open contour,
   bent a little towards the viewer, whose material is the leaf BDF with transparency 0, so it is
   Lambert reflection plus Lambert transmission (the defaults' optics: reflectance 0.18,
   transmittance 0.24 in green) and brighter lit from behind than from the front.
   Written for sprig's examples. */

Lsystem: 1
derivation length: 1
Axiom: @Mt("lambert", diffuse = (0.25, 0.3, 0.12)) !(0.08) @Gs f(1.5) @Gc(2) Blade

homomorphism
maximum depth: 2

Blade --> @Mt("leaf_bdf", specular = (0, 0, 0), value = 0.6, saturation = 0.8,
		translucency = 0.8, transparency = 0)
	/(90) @#(1) !(0.05) f(0.2) @Gc(2) ^(4) !(1.4) f(1.6) @Gc(3) ^(4) !(1.7) f(1.6) @Gc(3)
	^(5) !(1.0) f(1.4) @Gc(3) ^(5) !(0.02) f(1.1) @Ge(3)
endlsystem
