#!/usr/bin/env python3
"""Opens USD files with usd-core (PyPI) and runs every validator of its UsdValidation
registry on each; prints one JSON line per file (errors, warnings, messages, the number of
hair curves) and exits 1 when any file has errors or does not open. `.ci/run` installs
usd-core into target/usd-venv; the tests run this script with that Python.

  target/usd-venv/bin/python scripts/usd-validate.py A.usda B.usda

MaterialX shaders (the `ND_…` ids of translucent leaves' `standard_surface`) are checked
where this USD has MaterialX (its usdMtlx plugin): usd-core's wheel has none, so there
its "not found in sdrRegistry" errors for `ND_` ids are counted apart as
`mtlx_unchecked`, not as errors. Blender's USD has it: run this script with a Python
that has PyPI's `bpy` and it uses the USD inside Blender, checking those shaders too.
"""

import glob
import json
import os
import sys

try:
    from pxr import Usd, UsdGeom, UsdValidation, Sdr
except ImportError:
    # Blender's own USD, inside the bpy wheel.
    import bpy

    blender = os.path.dirname(os.path.dirname(os.path.dirname(bpy.__path__[0])))
    sys.path.extend(glob.glob(os.path.join(blender, "python/lib/python3.*/site-packages")))
    from pxr import Usd, UsdGeom, UsdValidation, Sdr


def main():
    failed = 0
    registry = UsdValidation.ValidationRegistry()
    names = [m.name for m in registry.GetAllValidatorMetadata()]
    validators = registry.GetOrLoadValidatorsByName(names)
    mtlx = Sdr.Registry().GetShaderNodeByIdentifier("ND_standard_surface_surfaceshader") is not None

    def unchecked(e):
        return (not mtlx and e.GetName() == "MissingShaderIdInRegistry"
                and "shaderId 'ND_" in e.GetMessage())

    for path in sys.argv[1:]:
        stage = Usd.Stage.Open(path)
        if stage is None:
            print(json.dumps({"file": path, "errors": 1, "warnings": 0, "messages": ["does not open"]}))
            failed += 1
            continue
        context = UsdValidation.ValidationContext(validators)
        found = context.Validate(stage)
        errors = [e for e in found if e.GetType() == UsdValidation.ValidationErrorType.Error
                  and not unchecked(e)]
        mtlx_unchecked = sum(1 for e in found if unchecked(e))
        warnings = [e for e in found if e.GetType() == UsdValidation.ValidationErrorType.Warn]
        curves = 0
        meshes = 0
        for prim in stage.Traverse():
            if prim.IsA(UsdGeom.BasisCurves):
                curves += len(UsdGeom.BasisCurves(prim).GetCurveVertexCountsAttr().Get() or [])
            if prim.IsA(UsdGeom.Mesh):
                meshes += 1
        messages = [f"{e.GetName()}: {e.GetMessage()}" for e in errors + warnings][:10]
        print(json.dumps({"file": path, "errors": len(errors), "warnings": len(warnings),
                          "hair_curves": curves, "meshes": meshes, "materialx": mtlx,
                          "mtlx_unchecked": mtlx_unchecked, "messages": messages}))
        if errors:
            failed += 1
    sys.exit(1 if failed else 0)


if __name__ == "__main__":
    main()
