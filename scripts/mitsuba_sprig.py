"""Mitsuba 3 plugins for scenes `sprig export` writes.

`sprig_translucent`: Lambert reflection plus Lambert transmission on both sides of a
surface (sprig's leaf BDF with transparency 0, and its `transmission` node). Mitsuba 3 has
no diffuse transmitter of its own. Parameters: `reflectance` and `transmittance`, each an
RGB value or a texture (a baked leaf).

    import mitsuba as mi
    mi.set_variant("llvm_ad_rgb")   # a JIT variant: Python plugins run vectorized
    import mitsuba_sprig            # registers the plugins
    scene = mi.load_file("scene.xml")
"""

import drjit as dr
import mitsuba as mi


def _luminance(c):
    return 0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2]


def _parameter(value):
    """A texture or a constant colour, with its mean luminance (to choose lobes by)."""
    if isinstance(value, mi.Texture):
        mean = value.mean()
        return value, float(mean[0] if dr.is_array_v(mean) else mean)
    return mi.Color3f(value), _luminance(value)


def _evaluate(parameter, si, active):
    if isinstance(parameter, mi.Texture):
        return mi.Color3f(parameter.eval(si, active))
    return parameter


class SprigTranslucent(mi.BSDF):
    def __init__(self, props):
        mi.BSDF.__init__(self, props)
        self.reflectance, r = _parameter(props["reflectance"])
        self.transmittance, t = _parameter(props["transmittance"])
        self.p_reflect = r / (r + t) if r + t > 0 else 1.0
        sides = mi.BSDFFlags.FrontSide | mi.BSDFFlags.BackSide
        reflection = mi.BSDFFlags.DiffuseReflection | sides
        transmission = mi.BSDFFlags.DiffuseTransmission | sides
        self.m_components = [reflection, transmission]
        self.m_flags = reflection | transmission

    def _reflectance(self, si, active):
        return _evaluate(self.reflectance, si, active)

    def _transmittance(self, si, active):
        return _evaluate(self.transmittance, si, active)

    def sample(self, ctx, si, sample1, sample2, active=True):
        cos_i = mi.Frame3f.cos_theta(si.wi)
        local = mi.warp.square_to_cosine_hemisphere(sample2)
        reflect = sample1 < self.p_reflect
        # Reflection leaves on the side the ray came from, transmission on the other.
        side = dr.select(reflect, dr.sign(cos_i), -dr.sign(cos_i))
        wo = mi.Vector3f(local.x, local.y, local.z * side)
        p_lobe = dr.select(reflect, self.p_reflect, 1.0 - self.p_reflect)
        bs = mi.BSDFSample3f()
        bs.wo = wo
        bs.pdf = p_lobe * mi.warp.square_to_cosine_hemisphere_pdf(local)
        bs.eta = 1.0
        bs.sampled_type = mi.UInt32(
            dr.select(reflect, int(mi.BSDFFlags.DiffuseReflection), int(mi.BSDFFlags.DiffuseTransmission))
        )
        bs.sampled_component = dr.select(reflect, mi.UInt32(0), mi.UInt32(1))
        weight = dr.select(reflect, self._reflectance(si, active), self._transmittance(si, active)) / p_lobe
        ok = active & (bs.pdf > 0) & (cos_i != 0)
        return bs, dr.select(ok, weight, mi.Color3f(0.0))

    def eval(self, ctx, si, wo, active=True):
        cos_i = mi.Frame3f.cos_theta(si.wi)
        cos_o = mi.Frame3f.cos_theta(wo)
        same = cos_i * cos_o > 0
        f = dr.select(same, self._reflectance(si, active), self._transmittance(si, active)) * dr.inv_pi * dr.abs(cos_o)
        return dr.select(active & (cos_i != 0), f, mi.Color3f(0.0))

    def pdf(self, ctx, si, wo, active=True):
        cos_i = mi.Frame3f.cos_theta(si.wi)
        cos_o = mi.Frame3f.cos_theta(wo)
        same = cos_i * cos_o > 0
        p_lobe = dr.select(same, self.p_reflect, 1.0 - self.p_reflect)
        return dr.select(active & (cos_i != 0), p_lobe * dr.abs(cos_o) * dr.inv_pi, 0.0)

    def eval_pdf(self, ctx, si, wo, active=True):
        return self.eval(ctx, si, wo, active), self.pdf(ctx, si, wo, active)

    def to_string(self):
        reflectance = self.texture if self.texture is not None else self.constant
        return f"SprigTranslucent[reflectance={reflectance}, transmittance={self.transmittance}]"


mi.register_bsdf("sprig_translucent", lambda props: SprigTranslucent(props))
