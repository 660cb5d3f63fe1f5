//! Finds plug-ins by role and name and builds them from their TOML table.

use crate::plugin::Role;
use crate::{CoreError, Result};
use serde::de::DeserializeOwned;
use std::any::{Any, TypeId};
use std::collections::BTreeMap;

/// Builds a plug-in of role `R` from its TOML parameter table.
pub type Factory<R> =
    Box<dyn Fn(&toml::Table) -> Result<Box<<R as Role>::Plugin>> + Send + Sync + 'static>;

/// A factory stored type-erased, with the role it was registered for.
type Entry = (TypeId, Box<dyn Any + Send + Sync>);

/// Maps `(role, name)` to a factory, so a pipeline config can pick an algorithm by name.
///
/// ```
/// use fusemap_core::plugin::{ExtrinsicCalibrator, ExtrinsicCalibratorRole, SpatialMapping};
/// use fusemap_core::{Registry, Result};
/// use nalgebra::Point3;
///
/// struct Identity;
/// impl SpatialMapping for Identity {
///     fn apply(&self, p: &Point3<f64>) -> Point3<f64> { *p }
///     fn kind(&self) -> &str { "identity" }
/// }
/// struct Fitter;
/// impl ExtrinsicCalibrator for Fitter {
///     fn fit(&self, _: &[Point3<f64>], _: &[Point3<f64>]) -> Result<Box<dyn SpatialMapping>> {
///         Ok(Box::new(Identity))
///     }
/// }
/// let mut reg = Registry::new();
/// reg.register::<ExtrinsicCalibratorRole>("identity", Box::new(|_| Ok(Box::new(Fitter))));
/// let fitter = reg.build::<ExtrinsicCalibratorRole>("identity", &toml::Table::new()).unwrap();
/// assert_eq!(fitter.fit(&[], &[]).unwrap().kind(), "identity");
/// ```
#[derive(Default)]
pub struct Registry {
    factories: BTreeMap<(&'static str, String), Entry>,
}

impl Registry {
    /// An empty registry.
    pub fn new() -> Self {
        Self::default()
    }

    /// Registers (or replaces) the factory of plug-in `name` for role `R`.
    pub fn register<R: Role>(&mut self, name: &str, factory: Factory<R>) {
        self.factories.insert(
            (R::NAME, name.to_owned()),
            (TypeId::of::<R>(), Box::new(factory)),
        );
    }

    /// Names registered for role `R`, sorted.
    pub fn names<R: Role>(&self) -> Vec<&str> {
        self.factories
            .keys()
            .filter(|(role, _)| *role == R::NAME)
            .map(|(_, name)| name.as_str())
            .collect()
    }

    /// Builds plug-in `name` of role `R`; an unknown name is an error listing the known ones.
    pub fn build<R: Role>(&self, name: &str, params: &toml::Table) -> Result<Box<R::Plugin>> {
        let factory = self
            .factories
            .get(&(R::NAME, name.to_owned()))
            .filter(|(id, _)| *id == TypeId::of::<R>())
            .and_then(|(_, f)| f.downcast_ref::<Factory<R>>())
            .ok_or_else(|| CoreError::UnknownPlugin {
                role: R::NAME,
                name: name.to_owned(),
                known: {
                    let names = self.names::<R>();
                    if names.is_empty() {
                        "none".to_owned()
                    } else {
                        names.join(", ")
                    }
                },
            })?;
        factory(params)
    }
}

/// Parses a plug-in's TOML table into its parameter struct (use `#[serde(deny_unknown_fields)]`
/// on it so typos are caught); errors name the role and plug-in.
pub fn parse_params<R: Role, P: DeserializeOwned>(name: &str, params: &toml::Table) -> Result<P> {
    P::deserialize(toml::Value::Table(params.clone())).map_err(|e| CoreError::BadParameters {
        role: R::NAME,
        name: name.to_owned(),
        problem: e.to_string(),
    })
}
