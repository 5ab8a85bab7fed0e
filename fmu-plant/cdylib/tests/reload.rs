//! Loading and unloading the library must not strand heap memory: the variable table is static
//! data built at compile time, not a table built on the heap once per load (the check itself is
//! shared by the FMU crates: tests/rust/reload.rs at the workspace root).

#![cfg(all(target_os = "linux", target_env = "gnu"))]

#[path = "../../../tests/rust/reload.rs"]
mod reload;

#[test]
fn reloading_the_library_strands_no_heap_memory() {
    reload::assert_reloading_strands_no_heap_memory(
        "fmu_plant_cdylib",
        "{0e6b7c1f-2a4d-4f0e-8d53-7b9a1c2e4f60}",
    );
}
