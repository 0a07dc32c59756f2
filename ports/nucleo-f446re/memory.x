/* STM32F446RE: 512 KiB flash in sectors 0-3 (16 KiB), 4 (64 KiB), 5-7 (128 KiB); 128 KiB SRAM.
   The image lives in sectors 0-5 (384 KiB); sectors 6 and 7 (0x0804_0000..0x0808_0000) hold the
   campaign position (station_board::position) and are never linked. */
MEMORY
{
  FLASH : ORIGIN = 0x08000000, LENGTH = 384K
  RAM   : ORIGIN = 0x20000000, LENGTH = 128K
}
