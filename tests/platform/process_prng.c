/*
 * Test-only stand-in for bcryptprimitives.dll under Wine 8, whose own
 * bcryptprimitives.dll lacks ProcessPrng (Windows 10 and later have it, and
 * Rust's std imports it for its hash-map seeds). It fills the buffer from
 * RtlGenRandom. Used next to the C master of tests/platform.rs only, never
 * shipped in an FMU.
 */
#include <windows.h>

BOOLEAN WINAPI SystemFunction036(PVOID buffer, ULONG length); /* RtlGenRandom, advapi32 */

BOOL WINAPI ProcessPrng(PBYTE data, SIZE_T len) {
    while (len > 0) {
        ULONG chunk = len > 0x10000000 ? 0x10000000 : (ULONG)len;
        if (!SystemFunction036(data, chunk)) return FALSE;
        data += chunk;
        len -= chunk;
    }
    return TRUE;
}
