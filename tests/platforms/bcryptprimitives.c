/*
 * A test-only stand-in for bcryptprimitives.dll, for wine versions that lack it
 * (Debian 12's wine 8.0). Rust's standard library on Windows 10 and later draws
 * its random seeds from ProcessPrng in that DLL, which every such Windows has;
 * without the DLL the loader refuses the FMU's binary. Built beside the test
 * master, it is found before any system copy. Never shipped in an FMU.
 *
 * ProcessPrng fills the buffer from the system's preferred generator
 * (BCryptGenRandom, which wine has) and, like the original, always succeeds.
 */
#include <windows.h>
#include <bcrypt.h>

__declspec(dllexport) BOOL WINAPI ProcessPrng(PBYTE data, SIZE_T size) {
    while (size > 0) {
        ULONG chunk = size > 0x40000000 ? 0x40000000 : (ULONG)size;
        if (BCryptGenRandom(NULL, data, chunk, BCRYPT_USE_SYSTEM_PREFERRED_RNG) != 0) return FALSE;
        data += chunk;
        size -= chunk;
    }
    return TRUE;
}
