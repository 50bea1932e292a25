//! Material modules in the turtle (thesis §4.7, Fig. 4.9): `@Mt` and `@Ms` are bound by
//! a [`Binder`] against the shader file for the target renderer; a finished material
//! applies to the surfaces that follow (saved by `[` as the colour is), and is stored
//! once in the scene's material library.

use super::SceneBuilder;
use sprig_lsystem::Module;
use sprig_material::{Arg, Binder, Outcome};

/// What the builder needs for material modules.
#[derive(Debug)]
pub struct MaterialModules {
    pub binder: Binder,
    /// The L-system's string literals (string parameters are their indices).
    pub strings: Vec<String>,
    /// Problems of the last pass.
    pub issues: Vec<MaterialIssue>,
    /// The shader-name literal of the tree being built (where its errors are reported).
    root_site: Option<u32>,
}

/// A material module that could not be bound, or was skipped.
#[derive(Debug, Clone, PartialEq)]
pub struct MaterialIssue {
    /// The string literal of the module's shader name (its place in the file), if any.
    pub string: Option<u32>,
    pub message: String,
    /// Skipped modules (another renderer's shader) are notes, not errors.
    pub error: bool,
}

impl MaterialModules {
    pub fn new(binder: Binder, strings: Vec<String>) -> Self {
        MaterialModules {
            binder,
            strings,
            issues: Vec::new(),
            root_site: None,
        }
    }

    pub(super) fn begin(&mut self) {
        self.issues.clear();
        self.root_site = None;
        let _ = self.binder.interrupt();
    }
}

impl SceneBuilder {
    /// Turns material modules on for the passes that follow.
    pub fn set_material_modules(&mut self, m: MaterialModules) {
        self.materials = Some(m);
    }

    /// Problems met by material modules in the last pass.
    pub fn material_issues(&self) -> &[MaterialIssue] {
        self.materials.as_ref().map_or(&[], |m| &m.issues)
    }

    /// Handles `@Mt` / `@Ms`; any other command ends a shade tree still waiting for
    /// sub-materials. Returns whether the command was a material module.
    pub(super) fn material_command(&mut self, modules: &[Module<'_>], origin: u32) -> bool {
        let is_module = modules.len() == 3
            && modules[0].symbol == b'@'
            && modules[1].symbol == b'M'
            && modules[1].param_count() == 0
            && matches!(modules[2].symbol, b't' | b's');
        if !is_module {
            if self.materials.as_ref().is_some_and(|m| m.binder.pending()) {
                self.material_interrupt();
            }
            return false;
        }
        if self.materials.is_none() {
            // Material modules off: ignored, as cpfg does.
            return true;
        }
        let color = self.turtle.state.drawing.color;
        // The tokens read the material table as it holds it (thesis §4.5).
        let colors = &self.scene.colors;
        let table = (!colors.colormap).then(|| colors.written(color)).flatten();
        let Some(mm) = self.materials.as_mut() else {
            return true;
        };
        let module = modules[2];
        let sub = module.symbol == b's';
        let Some(name) = module.string_param(0) else {
            mm.issues.push(MaterialIssue {
                string: None,
                message: format!(
                    "a material module starts with the shader's name in quotes: `@M{}(\"phong\", …)`",
                    module.symbol as char
                ),
                error: true,
            });
            return true;
        };
        if !sub {
            mm.root_site = Some(name);
        }
        let text = |i: u32| mm.strings.get(i as usize).map_or("", String::as_str);
        let shader = text(name).to_string();
        let args: Vec<Arg> = (1..module.param_count())
            .map(|k| match module.string_param(k) {
                Some(i) => Arg::Text(text(i)),
                None => Arg::Number(module.param(k)),
            })
            .collect();
        mm.binder.place = origin;
        match mm.binder.module(
            &mut self.scene.materials,
            sub,
            &shader,
            &args,
            table.as_ref(),
        ) {
            Ok(Outcome::Material(id)) => self.turtle.state.drawing.material = Some(id.0),
            Ok(Outcome::Pending) => {}
            Ok(Outcome::Skipped(why)) => mm.issues.push(MaterialIssue {
                string: Some(name),
                message: format!("skipped: {why}"),
                error: false,
            }),
            Err(message) => mm.issues.push(MaterialIssue {
                string: Some(name),
                message,
                error: true,
            }),
        }
        true
    }

    /// A shade tree still waiting for `@Ms` modules is an error where its `@Mt` is.
    pub(super) fn material_interrupt(&mut self) {
        let Some(mm) = self.materials.as_mut() else {
            return;
        };
        if let Err(message) = mm.binder.interrupt() {
            mm.issues.push(MaterialIssue {
                string: mm.root_site,
                message,
                error: true,
            });
        }
    }
}
