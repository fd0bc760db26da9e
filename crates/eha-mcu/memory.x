/* ARM MPS2 AN500 (Cortex-M7), as qemu-system-arm -M mps2-an500 models it */
MEMORY
{
  FLASH : ORIGIN = 0x00000000, LENGTH = 4M
  RAM : ORIGIN = 0x20000000, LENGTH = 4M
}
