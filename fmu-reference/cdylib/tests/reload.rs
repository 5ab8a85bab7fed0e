//! Loading and unloading the library must not strand heap memory: the variable table is static
//! data built at compile time, not a table built on the heap once per load (the check itself is
//! shared by the FMU crates: tests/rust/reload.rs at the workspace root).

#![cfg(all(target_os = "linux", target_env = "gnu"))]

#[path = "../../../tests/rust/reload.rs"]
mod reload;

#[test]
fn reloading_the_library_strands_no_heap_memory() {
    reload::assert_reloading_strands_no_heap_memory(
        "fmu_reference_cdylib",
        "{5d0c7a52-8f4e-4d1b-9a57-3c2e61f0b9a4}",
    );
}
