<?xml version="1.0"?>
<!DOCTYPE robot [ <!ENTITY m "1"> ]>
<robot name="r">
  <link name="base"/>
</robot>
