/*
 * Target HAL skeleton for a generic STM32F4-class Cortex-M4F (512 KB flash, 128 KB RAM), register level,
 * no vendor library. It models what the firmware core needs to boot and talk: the cycle counter as the
 * device clock and USART2 (PA2, polled, 57600 8N1 from the 16 MHz HSI) to the radio modem. The 7-input
 * timer-triggered ADC scan and the three 8-bit trim DACs are not modelled yet and report
 * HAL_ERR_UNSUPPORTED (the part's own DAC has two 12-bit channels; the board needs an external one).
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
#define USART_CR1_UE (1u << 13)
#define USART_CR1_TE (1u << 3)

/* Debug cycle counter. */
#define DEMCR REG32(0xE000EDFCu)
#define DEMCR_TRCENA (1u << 24)
#define DWT_CTRL REG32(0xE0001000u)
#define DWT_CYCCNT REG32(0xE0001004u)
#define DWT_CTRL_CYCCNTENA (1u << 0)

#define CORE_CLOCK_HZ 16000000u /* HSI after reset; no PLL set-up in this skeleton */
#define UART_BAUD 57600u

/* 16 MHz / (16 * 57600) = 17.36: mantissa 17, fraction round(0.36 * 16) = 6. */
#define USART2_BRR_57600 ((17u << 4) | 6u)

static uint32_t cycles_last;
static uint64_t cycles_high; /* the 32-bit counter's wraps, extended to 64 bits */

hal_status_t hal_init(void)
{
    DEMCR |= DEMCR_TRCENA;
    DWT_CYCCNT = 0u;
    DWT_CTRL |= DWT_CTRL_CYCCNTENA;
    cycles_last = 0u;
    cycles_high = 0u;

    RCC_AHB1ENR |= RCC_AHB1ENR_GPIOAEN;
    RCC_APB1ENR |= RCC_APB1ENR_USART2EN;
    GPIOA_MODER = (GPIOA_MODER & ~(3u << 4)) | (2u << 4);   /* PA2 alternate function */
    GPIOA_AFRL = (GPIOA_AFRL & ~(0xFu << 8)) | (7u << 8);   /* AF7 = USART2 */
    USART2_BRR = USART2_BRR_57600;
    USART2_CR1 = USART_CR1_UE | USART_CR1_TE;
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

uint32_t hal_uart_baud(void)
{
    return UART_BAUD;
}

hal_status_t hal_wait_for_event(void)
{
    __asm__ volatile("wfi");
    return HAL_OK;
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
