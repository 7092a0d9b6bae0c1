//! Built models by their input: a script that fires the same gun many times
//! (a timing loop, an optimiser revisiting a point) parses and validates it
//! once. The key is the gun and pellet *texts* (files are read on every
//! call, so an edited file is a new key) and the overrides.

use crate::input_error;
use airgun::model::Model;
use airgun::{Request, Setup};
use pyo3::PyResult;
use std::collections::HashMap;
use std::sync::{Arc, Mutex};

/// Entries kept before the cache starts afresh.
const CAPACITY: usize = 256;

type Key = ([(String, String); 2], Vec<String>);
type Built = Arc<(Setup, Model)>;

static CACHE: Mutex<Option<HashMap<Key, Built>>> = Mutex::new(None);

/// The setup and validated model of `req`'s gun, pellet and overrides.
pub fn setup_and_model(req: &Request) -> PyResult<Built> {
    let texts = Setup::read(&req.gun, &req.pellet).map_err(input_error)?;
    let key: Key = (texts, req.sets.clone());
    if let Some(hit) = CACHE
        .lock()
        .expect("cache lock")
        .as_ref()
        .and_then(|m| m.get(&key))
    {
        return Ok(hit.clone());
    }
    let [(go, gt), (po, pt)] = &key.0;
    let mut setup = Setup::from_text(go, gt, po, pt).map_err(input_error)?;
    for s in &req.sets {
        setup.set(s).map_err(input_error)?;
    }
    let model = setup.model().map_err(input_error)?;
    let built = Arc::new((setup, model));
    let mut guard = CACHE.lock().expect("cache lock");
    let map = guard.get_or_insert_with(HashMap::new);
    if map.len() >= CAPACITY {
        map.clear();
    }
    map.insert(key, built.clone());
    Ok(built)
}
