//! Reading an imager's or detector's `--params` TOML table: typed values with errors that
//! name the key.

use crate::window::Window;
use fusemap_core::{CoreError, Result};

/// The boolean at `key`, if given; an error naming the key if it is not `true` or `false`.
pub fn flag(t: &toml::Table, key: &str) -> Result<Option<bool>> {
    t.get(key)
        .map(|v| {
            v.as_bool()
                .ok_or_else(|| CoreError::invalid(key, "must be true or false"))
        })
        .transpose()
}

/// The finite number (float or integer) at `key`, if given; an error naming the key
/// otherwise.
pub fn number(t: &toml::Table, key: &str) -> Option<Result<f64>> {
    t.get(key).map(|v| {
        v.as_float()
            .or(v.as_integer().map(|i| i as f64))
            .filter(|x| x.is_finite())
            .ok_or_else(|| CoreError::invalid(key, "must be a number"))
    })
}

/// The window named at `key` (`none`, `hann` or `taylor`), if given; an error naming the key
/// otherwise.
pub fn window(t: &toml::Table, key: &str) -> Result<Option<Window>> {
    t.get(key)
        .map(|v| {
            v.as_str()
                .and_then(|name| Window::parse(name).ok())
                .ok_or_else(|| CoreError::invalid(key, "must be \"none\", \"hann\" or \"taylor\""))
        })
        .transpose()
}
