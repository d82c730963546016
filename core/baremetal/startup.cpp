// Minimal Cortex-M7 start-up: vector table, reset handler (FPU on, .data copied from flash,
// .bss zeroed, static constructors run, main called). No C library start-up code (crt0) and
// no OS; the symbols come from cortex_m7.ld.
#include <cstdint>

extern "C" {
extern std::uint32_t _sidata[], _sdata[], _edata[], _sbss[], _ebss[], _estack[];
extern void (*__init_array_start[])();
extern void (*__init_array_end[])();
int main();
void Reset_Handler();
void Default_Handler();
}

namespace {
// Coprocessor Access Control Register: full access to CP10 and CP11 (the FPU).
volatile std::uint32_t& cpacr() { return *reinterpret_cast<volatile std::uint32_t*>(0xE000ED88U); }
}  // namespace

extern "C" void Default_Handler() {
  for (;;) {
  }
}

extern "C" void Reset_Handler() {
  cpacr() = cpacr() | (0xFU << 20U);
  __asm volatile("dsb\n\tisb" ::: "memory");
  for (std::uint32_t *src = _sidata, *dst = _sdata; dst < _edata;) *dst++ = *src++;
  for (std::uint32_t* dst = _sbss; dst < _ebss;) *dst++ = 0U;
  for (auto* ctor = __init_array_start; ctor < __init_array_end; ++ctor) (*ctor)();
  (void)main();
  Default_Handler();
}

// Cortex-M core exceptions only (entries 0-15); a real part adds its IRQs after these.
using Vector = void (*)();
extern "C" __attribute__((section(".isr_vector"), used)) const Vector g_vectors[16] = {
    reinterpret_cast<Vector>(_estack),  // initial stack pointer
    Reset_Handler,
    Default_Handler,  // NMI
    Default_Handler,  // HardFault
    Default_Handler,  // MemManage
    Default_Handler,  // BusFault
    Default_Handler,  // UsageFault
    nullptr,          // reserved
    nullptr,          // reserved
    nullptr,          // reserved
    nullptr,          // reserved
    Default_Handler,  // SVCall
    Default_Handler,  // DebugMonitor
    nullptr,          // reserved
    Default_Handler,  // PendSV
    Default_Handler,  // SysTick
};
