//! Messages through a real C `printf`-style variadic logger (fmi-sys's `logger.c`, which formats
//! with `vsnprintf`): printf directives inside a message arrive as literal text, because the FMU
//! always passes the format `"%s"` and the text as its argument.

mod fmi_common;

use std::sync::Mutex;

use fmi2_export::abi::*;
use fmu_controller_cdylib::exports::*;

/// Messages the C logger forwarded to the `log` crate: (instance name, text).
static RECEIVED: Mutex<Vec<(String, String)>> = Mutex::new(Vec::new());

struct Collect;

impl log::Log for Collect {
    fn enabled(&self, _: &log::Metadata) -> bool {
        true
    }
    fn log(&self, record: &log::Record) {
        RECEIVED
            .lock()
            .unwrap()
            .push((record.target().to_string(), record.args().to_string()));
    }
    fn flush(&self) {}
}

static COLLECT: Collect = Collect;

#[test]
fn printf_directives_in_messages_arrive_as_text() {
    log::set_logger(&COLLECT).unwrap();
    log::set_max_level(log::LevelFilter::Trace);
    // fmi-sys's variadic C logger has exactly the fmi2CallbackLogger signature (checked here by
    // the compiler).
    let logger: fmi2CallbackLogger = Some(fmi_sys::fmi2::logger::callback_logger_handler);
    let callbacks = fmi2CallbackFunctions {
        logger,
        allocateMemory: Some(libc::calloc),
        freeMemory: Some(libc::free),
        stepFinished: None,
        componentEnvironment: std::ptr::null_mut(),
    };
    let name = "quad%s%n%x-100%";
    let c = fmi_common::instantiate_cs(name, &callbacks, true);
    unsafe {
        assert!(!c.is_null());
        let category = c"no-such-category-%s%n%d-50%";
        let cats = [category.as_ptr()];
        assert_eq!(fmi2SetDebugLogging(c, 1, 1, cats.as_ptr()), fmi2Error);
        fmi2FreeInstance(c);
    }
    let received = RECEIVED.lock().unwrap();
    assert!(
        received.iter().any(|(instance, text)| instance == name
            && text.contains("unknown log category \"no-such-category-%s%n%d-50%\"")),
        "{received:?}"
    );
    // Every record came from this instance, its name passed through untouched.
    assert!(
        received.iter().all(|(instance, _)| instance == name),
        "{received:?}"
    );
}
