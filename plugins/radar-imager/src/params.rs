//! Reading an imager's or detector's `--params` TOML table: typed values with errors that
//! name the key.

use crate::window::Window;
use fusemap_core::{CoreError, Result};

/// The boolean at `key`, if given; an error naming the key if it is not `true` or `false`.
pub(crate) fn flag(t: &toml::Table, key: &str) -> Result<Option<bool>> {
    t.get(key)
        .map(|v| {
            v.as_bool()
                .ok_or_else(|| CoreError::invalid(key, "must be true or false"))
        })
        .transpose()
}

/// The finite number (float or integer) at `key`, if given; an error naming the key
/// otherwise.
pub(crate) fn number(t: &toml::Table, key: &str) -> Option<Result<f64>> {
    t.get(key).map(|v| {
        v.as_float()
            .or(v.as_integer().map(|i| i as f64))
            .filter(|x| x.is_finite())
            .ok_or_else(|| CoreError::invalid(key, "must be a number"))
    })
}

/// The window named at `key` (`none`, `hann` or `taylor`), if given; an error naming the key
/// otherwise.
pub(crate) fn window(t: &toml::Table, key: &str) -> Result<Option<Window>> {
    t.get(key)
        .map(|v| {
            v.as_str()
                .and_then(|name| Window::parse(name).ok())
                .ok_or_else(|| CoreError::invalid(key, "must be \"none\", \"hann\" or \"taylor\""))
        })
        .transpose()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn values_are_read_and_wrong_types_named() {
        let t: toml::Table = "on = true\nx = 3\ny = 2.5\nbad = \"yes\"".parse().unwrap();
        assert_eq!(flag(&t, "on").unwrap(), Some(true));
        assert_eq!(flag(&t, "missing").unwrap(), None);
        assert!(flag(&t, "bad").unwrap_err().to_string().contains("bad"));
        assert_eq!(number(&t, "x").unwrap().unwrap(), 3.0);
        assert_eq!(number(&t, "y").unwrap().unwrap(), 2.5);
        assert!(number(&t, "missing").is_none());
        assert!(number(&t, "bad").unwrap().is_err());
        let t: toml::Table = "w = \"taylor\"\nbad = \"kaiser\"".parse().unwrap();
        assert_eq!(window(&t, "w").unwrap(), Some(Window::Taylor));
        assert_eq!(window(&t, "missing").unwrap(), None);
        assert!(window(&t, "bad").unwrap_err().to_string().contains("bad"));
    }
}
