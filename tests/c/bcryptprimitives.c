/*
 * A stand-in for Windows' bcryptprimitives.dll, for the tests only: Rust's standard library on
 * Windows draws its random numbers (hash-map seeds) from ProcessPrng of bcryptprimitives.dll,
 * which wine 8 does not provide, so an FMU built by Rust fails to load under it. Placed next to
 * a test host run under wine, this DLL is found first and answers ProcessPrng from
 * RtlGenRandom (advapi32's SystemFunction036). Never shipped in an FMU: on Windows the system's
 * own DLL is used.
 *
 *   x86_64-w64-mingw32-gcc -shared -O2 tests/c/bcryptprimitives.c -o bcryptprimitives.dll
 */
#include <windows.h>

/* advapi32's RtlGenRandom, declared here because ntsecapi.h needs more of the SDK. */
BOOLEAN WINAPI SystemFunction036(PVOID buffer, ULONG length);

/* Fills `data` with `length` random bytes; TRUE on success (Rust's std ignores the result,
 * which on Windows 10 and later is always TRUE). */
__declspec(dllexport) BOOL WINAPI ProcessPrng(PBYTE data, SIZE_T length) {
    while (length > 0) {
        const ULONG chunk = length > 0x10000000 ? 0x10000000 : (ULONG)length;
        if (!SystemFunction036(data, chunk)) return FALSE;
        data += chunk;
        length -= chunk;
    }
    return TRUE;
}
