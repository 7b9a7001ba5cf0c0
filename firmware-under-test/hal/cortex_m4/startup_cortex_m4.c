/*
 * Minimal start-up for a Cortex-M4F: the vector table (16 core entries + 82 interrupts of an STM32F4
 * class part, all but reset on a default handler), FPU enable, .data copy, .bss zeroing, then main.
 * Symbols come from stm32f4_generic.ld.
 */
#include <stdint.h>

extern uint32_t _sidata[]; /* load address of .data in flash */
extern uint32_t _sdata[];
extern uint32_t _edata[];
extern uint32_t _sbss[];
extern uint32_t _ebss[];
extern uint32_t _estack[];

int main(void);
void Reset_Handler(void);
void Default_Handler(void);

#define SCB_CPACR (*(volatile uint32_t *)(uintptr_t)0xE000ED88u)

void Reset_Handler(void)
{
    /* Full access to CP10 and CP11 (the FPU) before any code can use a floating-point register. */
    SCB_CPACR |= (0xFu << 20);
    __asm__ volatile("dsb\n\tisb" ::: "memory");

    const uint32_t *source = _sidata;
    for (uint32_t *destination = _sdata; destination < _edata;) {
        *destination++ = *source++;
    }
    for (uint32_t *destination = _sbss; destination < _ebss;) {
        *destination++ = 0u;
    }
    (void)main();
    for (;;) {
    }
}

/* An unexpected interrupt or fault: stop here, where a debugger sees it. */
void Default_Handler(void)
{
    for (;;) {
    }
}

typedef void (*vector_t)(void);

#define CORE_VECTORS 15u /* after the initial stack pointer */
#define IRQ_VECTORS 82u

/* The initial stack pointer is a data address: a struct keeps it apart from the handlers, as ISO C
 * forbids converting an object pointer to a function pointer. */
typedef struct {
    uint32_t *initial_stack_pointer;
    vector_t core[CORE_VECTORS];
    vector_t irq[IRQ_VECTORS];
} vector_table_t;

#define D Default_Handler
#define D10 D, D, D, D, D, D, D, D, D, D

__attribute__((section(".isr_vector"), used)) const vector_table_t vector_table = {
    _estack,
    {
        Reset_Handler, /* reset */
        D,             /* NMI */
        D,             /* hard fault */
        D,             /* memory management fault */
        D,             /* bus fault */
        D,             /* usage fault */
        0, 0, 0, 0,    /* reserved */
        D,             /* SVCall */
        D,             /* debug monitor */
        0,             /* reserved */
        D,             /* PendSV */
        D,             /* SysTick */
    },
    {D10, D10, D10, D10, D10, D10, D10, D10, D, D},
};

_Static_assert(sizeof(vector_table_t) == 4u * (1u + CORE_VECTORS + IRQ_VECTORS), "98 vector entries");
