/* Test set-up only, never part of the FMU: Wine 8 has no bcryptprimitives.dll, whose ProcessPrng
 * Rust's standard library imports on Windows (every Windows 10 and later has it). This stub,
 * placed beside the test runner under Wine, forwards it to advapi32's SystemFunction036
 * (RtlGenRandom). Built by scripts/windows.sh with zig cc. */
#include <windows.h>

BOOLEAN WINAPI SystemFunction036(PVOID buffer, ULONG length);

__declspec(dllexport) BOOL WINAPI ProcessPrng(PBYTE data, SIZE_T length) {
    while (length > 0) {
        ULONG chunk = length > 0x40000000 ? 0x40000000 : (ULONG)length;
        if (!SystemFunction036(data, chunk)) return FALSE;
        data += chunk;
        length -= chunk;
    }
    return TRUE;
}
