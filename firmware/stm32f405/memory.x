/* STM32F405RG as QEMU's netduinoplus2 maps it: 1 MiB flash, 128 KiB SRAM (the 64 KiB CCM at
   0x1000_0000 is left unused). cortex-m-rt puts the stack at the top of RAM, growing down
   towards the statics. */
MEMORY
{
  FLASH : ORIGIN = 0x08000000, LENGTH = 1024K
  RAM   : ORIGIN = 0x20000000, LENGTH = 128K
}
