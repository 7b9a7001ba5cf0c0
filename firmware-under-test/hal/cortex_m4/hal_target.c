/*
 * Target HAL skeleton for a generic STM32F4-class Cortex-M4F (512 KB flash, 128 KB RAM), register level,
 * no vendor library. It models what the firmware core needs to boot and talk: the cycle counter as the
 * device clock and USART2 (PA2, polled, 57600 8N1 from the 16 MHz HSI) to the radio modem. The 7-input
 * timer-triggered ADC scan and the three 8-bit trim DACs are not modelled yet and report
 * HAL_ERR_UNSUPPORTED (the part's own DAC has two 12-bit channels; the board needs an external one).
 * Also: the independent watchdog (IWDG, LSI ~32 kHz), the reset cause from RCC_CSR, a software reset
 * through SCB_AIRCR, retained RAM in .noinit, USART2 receive (PA3, polled), and the NVM image read from
 * the last flash sector (writing needs a sector erase and programming sequence: not modelled yet).
 * Built by scripts/build-firmware-target.sh (docs/firmware.md, "Cortex-M4 build").
 */
#include <stdint.h>

#include "hal.h"

#define REG32(address) (*(volatile uint32_t *)(uintptr_t)(address))

/* Reset and clock control. */
#define RCC_BASE 0x40023800u
#define RCC_AHB1ENR REG32(RCC_BASE + 0x30u)
#define RCC_APB1ENR REG32(RCC_BASE + 0x40u)
#define RCC_AHB1ENR_GPIOAEN (1u << 0)
#define RCC_APB1ENR_USART2EN (1u << 17)

/* GPIO port A: PA2 = USART2_TX, alternate function 7. */
#define GPIOA_BASE 0x40020000u
#define GPIOA_MODER REG32(GPIOA_BASE + 0x00u)
#define GPIOA_AFRL REG32(GPIOA_BASE + 0x20u)

/* USART2. */
#define USART2_BASE 0x40004400u
#define USART2_SR REG32(USART2_BASE + 0x00u)
#define USART2_DR REG32(USART2_BASE + 0x04u)
#define USART2_BRR REG32(USART2_BASE + 0x08u)
#define USART2_CR1 REG32(USART2_BASE + 0x0Cu)
#define USART_SR_TXE (1u << 7)
#define USART_SR_RXNE (1u << 5)
#define USART_SR_TC (1u << 6)
#define USART_SR_ORE (1u << 3)
#define USART_CR1_RE (1u << 2)
#define USART_CR1_UE (1u << 13)
#define USART_CR1_TE (1u << 3)

/* Debug cycle counter. */
#define DEMCR REG32(0xE000EDFCu)
#define DEMCR_TRCENA (1u << 24)
#define DWT_CTRL REG32(0xE0001000u)
#define DWT_CYCCNT REG32(0xE0001004u)
#define DWT_CTRL_CYCCNTENA (1u << 0)

/* Independent watchdog: clocked by the ~32 kHz LSI; prescaler /32 gives 1 ms per count. */
#define IWDG_BASE 0x40003000u
#define IWDG_KR REG32(IWDG_BASE + 0x00u)
#define IWDG_PR REG32(IWDG_BASE + 0x04u)
#define IWDG_RLR REG32(IWDG_BASE + 0x08u)
#define IWDG_SR REG32(IWDG_BASE + 0x0Cu)
#define IWDG_KEY_ENABLE 0xCCCCu
#define IWDG_KEY_ACCESS 0x5555u
#define IWDG_KEY_RELOAD 0xAAAAu
#define IWDG_PR_DIV32 3u
#define IWDG_RLR_MAX 0xFFFu

/* Reset flags. */
#define RCC_CSR REG32(RCC_BASE + 0x74u)
#define RCC_CSR_RMVF (1u << 24)
#define RCC_CSR_BORRSTF (1u << 25) /* set by a brown-out, and by a power-on (which also sets PORRSTF) */
#define RCC_CSR_PORRSTF (1u << 27)
#define RCC_CSR_SFTRSTF (1u << 28)
#define RCC_CSR_IWDGRSTF (1u << 29)

/* System control block: software reset. */
#define SCB_AIRCR REG32(0xE000ED0Cu)
#define SCB_AIRCR_SYSRESETREQ 0x05FA0004u

/* The NVM image lives at the start of flash sector 7 (128 KB at 0x08060000), outside the program. */
#define NVM_BASE 0x08060000u
#define NVM_BYTES 1024u

#define CORE_CLOCK_HZ 16000000u /* HSI after reset; no PLL set-up in this skeleton */
#define UART_BAUD 57600u

/* 16 MHz / (16 * 57600) = 17.36: mantissa 17, fraction round(0.36 * 16) = 6. */
#define USART2_BRR_57600 ((17u << 4) | 6u)

static uint32_t cycles_last;
static hal_reset_cause_t reset_cause;
/* Survives a watchdog or software reset: the startup code neither copies nor zeroes .noinit. */
static uint8_t retained_ram[32] __attribute__((section(".noinit")));
static uint64_t cycles_high; /* the 32-bit counter's wraps, extended to 64 bits */

hal_status_t hal_init(void)
{
    DEMCR |= DEMCR_TRCENA;
    DWT_CYCCNT = 0u;
    DWT_CTRL |= DWT_CTRL_CYCCNTENA;
    cycles_last = 0u;
    cycles_high = 0u;

    uint32_t csr = RCC_CSR;
    reset_cause = (csr & RCC_CSR_IWDGRSTF) != 0u   ? HAL_RESET_WATCHDOG
                  : (csr & RCC_CSR_SFTRSTF) != 0u ? HAL_RESET_SOFTWARE
                  : (csr & (RCC_CSR_BORRSTF | RCC_CSR_PORRSTF)) == RCC_CSR_BORRSTF ? HAL_RESET_BROWN_OUT
                                                  : HAL_RESET_POWER_ON;
    RCC_CSR = csr | RCC_CSR_RMVF; /* clear the flags so the next reset reports its own cause */

    RCC_AHB1ENR |= RCC_AHB1ENR_GPIOAEN;
    RCC_APB1ENR |= RCC_APB1ENR_USART2EN;
    GPIOA_MODER = (GPIOA_MODER & ~(0xFu << 4)) | (0xAu << 4);  /* PA2, PA3 alternate function */
    GPIOA_AFRL = (GPIOA_AFRL & ~(0xFFu << 8)) | (0x77u << 8);  /* AF7 = USART2 TX, RX */
    USART2_BRR = USART2_BRR_57600;
    USART2_CR1 = USART_CR1_UE | USART_CR1_TE | USART_CR1_RE;
    return HAL_OK;
}

/* Must be called at least once per counter wrap (268 s at 16 MHz); the main loop calls it far more. */
uint64_t hal_time_ns(void)
{
    uint32_t now = DWT_CYCCNT;
    if (now < cycles_last) {
        cycles_high += (uint64_t)1u << 32;
    }
    cycles_last = now;
    uint64_t cycles = cycles_high | now;
    return cycles * 1000000000u / CORE_CLOCK_HZ; /* 62.5 ns per cycle: exact in 64 bits for 36 years */
}

hal_status_t hal_adc_start_scan(uint32_t period_us, hal_adc_scan_isr_t isr)
{
    (void)period_us;
    (void)isr;
    return HAL_ERR_UNSUPPORTED; /* TIM-triggered 7-channel scan with DMA: not modelled */
}

hal_status_t hal_adc_stop(void)
{
    return HAL_ERR_UNSUPPORTED;
}

hal_status_t hal_dac_write(uint8_t channel, uint8_t code)
{
    if (channel >= HAL_DAC_CHANNELS) {
        return HAL_ERR_ARG;
    }
    (void)code;
    return HAL_ERR_UNSUPPORTED; /* three 8-bit trims: an external DAC, not modelled */
}

/* The transmit "FIFO" is the data register: one byte when TXE is set. */
size_t hal_uart_tx_free(void)
{
    return (USART2_SR & USART_SR_TXE) != 0u ? 1u : 0u;
}

size_t hal_uart_write(const uint8_t *data, size_t len)
{
    if (data == NULL || len == 0u || hal_uart_tx_free() == 0u) {
        return 0u;
    }
    USART2_DR = data[0];
    return 1u;
}

int hal_uart_tx_idle(void)
{
    return (USART2_SR & USART_SR_TC) != 0u;
}

uint32_t hal_uart_baud(void)
{
    return UART_BAUD;
}

hal_status_t hal_wait_for_event(void)
{
    __asm__ volatile("wfi");
    return HAL_OK;
}

hal_status_t hal_watchdog_start(uint32_t timeout_us)
{
    uint32_t counts = timeout_us / 1000u; /* 1 ms per count at LSI / 32 */
    if (counts == 0u || counts > IWDG_RLR_MAX) {
        return HAL_ERR_ARG;
    }
    IWDG_KR = IWDG_KEY_ENABLE;
    IWDG_KR = IWDG_KEY_ACCESS;
    IWDG_PR = IWDG_PR_DIV32;
    IWDG_RLR = counts;
    while (IWDG_SR != 0u) {
        /* the prescaler and reload updates cross into the LSI domain */
    }
    IWDG_KR = IWDG_KEY_RELOAD;
    return HAL_OK;
}

void hal_watchdog_kick(void)
{
    IWDG_KR = IWDG_KEY_RELOAD;
}

hal_reset_cause_t hal_reset_cause(void)
{
    return reset_cause;
}

hal_status_t hal_reset(void)
{
    __asm__ volatile("dsb");
    SCB_AIRCR = SCB_AIRCR_SYSRESETREQ;
    __asm__ volatile("dsb");
    for (;;) {
    }
}

void *hal_retained_ram(size_t *bytes)
{
    if (bytes != NULL) {
        *bytes = sizeof retained_ram;
    }
    return retained_ram;
}

size_t hal_nvm_size(void)
{
    return NVM_BYTES;
}

hal_status_t hal_nvm_read(uint32_t offset, uint8_t *buffer, size_t len)
{
    if (buffer == NULL || offset > NVM_BYTES || len > NVM_BYTES - offset) {
        return HAL_ERR_ARG;
    }
    const volatile uint8_t *flash = (const volatile uint8_t *)(uintptr_t)(NVM_BASE + offset);
    for (size_t i = 0; i < len; ++i) {
        buffer[i] = flash[i];
    }
    return HAL_OK;
}

hal_status_t hal_nvm_write(uint32_t offset, const uint8_t *data, size_t len)
{
    if (data == NULL || offset > NVM_BYTES || len > NVM_BYTES - offset) {
        return HAL_ERR_ARG;
    }
    return HAL_ERR_UNSUPPORTED; /* sector erase + word programming (FLASH_KEYR, FLASH_CR): not modelled */
}

/* The receive "FIFO" is the data register: one byte when RXNE is set. */
size_t hal_uart_read(uint8_t *buffer, size_t capacity)
{
    if (buffer == NULL || capacity == 0u) {
        return 0u;
    }
    uint32_t sr = USART2_SR;
    if ((sr & (USART_SR_RXNE | USART_SR_ORE)) == 0u) {
        return 0u;
    }
    buffer[0] = (uint8_t)(USART2_DR & 0xFFu); /* reading DR also clears an overrun */
    return (sr & USART_SR_RXNE) != 0u ? 1u : 0u;
}

hal_status_t hal_battery_mv(uint16_t *millivolts)
{
    (void)millivolts;
    return HAL_ERR_UNSUPPORTED; /* the board's battery divider on an ADC input: not modelled */
}

void hal_assert_failed(const char *file, int line, const char *expression)
{
    (void)file;
    (void)line;
    (void)expression;
    __asm__ volatile("cpsid i");
    for (;;) {
        __asm__ volatile("bkpt #0"); /* halts under a debugger; without one, a hard fault */
    }
}
